# The Python module, tested with pytest under the interpreter it was built
# for, against the build tree's package; and the installed package.
if(NOT TARGET _incline)
  return()
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy"
                RESULT_VARIABLE incline_pytest_missing OUTPUT_QUIET ERROR_QUIET)
if(incline_pytest_missing)
  message(WARNING "The Python tests need pytest and numpy for ${Python_EXECUTABLE} "
                  "(python3-pytest, python3-numpy); they are not registered.")
  return()
endif()

set(env
  PYTHONPATH=${INCLINE_PYTHON_BUILD_DIR}
  INCLINE_CLI=$<$<TARGET_EXISTS:incline>:$<TARGET_FILE:incline>>
  INCLINE_VERSION=${PROJECT_VERSION}
  INCLINE_SHARED_DATA_DIR=${INCLINE_SHARED_DATA_DIR}
  INCLINE_SOURCE_DIR=${PROJECT_SOURCE_DIR})
foreach(suite module maps raycast localizer runs readme sweep bag)
  add_test(NAME python.${suite}
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${suite} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 600)
endforeach()

# `cmake --install` of the python component into a scratch prefix, then
# `import incline` from there with the build tree out of sight.
add_test(NAME python.installed
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_prefix
          -DPYTHON=${Python_EXECUTABLE} -DPACKAGE_DIR=${INCLINE_PYTHON_INSTALL_DIR}
          -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_installed_test.cmake)
set_tests_properties(python.installed PROPERTIES TIMEOUT 120)
