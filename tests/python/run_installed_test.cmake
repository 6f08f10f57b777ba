# Installs the python component of BUILD_DIR into PREFIX and imports it from
# there, with only PREFIX/PACKAGE_DIR on the path.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                        --component python
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
set(ENV{PYTHONPATH} ${PREFIX}/${PACKAGE_DIR})
execute_process(
  COMMAND ${PYTHON} -c "import incline, numpy; assert incline.__file__.startswith('${PREFIX}'), incline.__file__; assert incline.__version__ == '${VERSION}', incline.__version__; m = incline.Map.build(numpy.array([[0.05, 0.05, 0.05], [1.05, 0.05, 0.05]]), resolution=0.1, seed=(0.05, 0.05)); import importlib, importlib.util; importlib.util.find_spec('yaml') is None or importlib.import_module('incline.sweep').load; print('installed incline', incline.__version__, m.shape, incline.__file__)"
  WORKING_DIRECTORY ${PREFIX}
  RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "import from the installed tree failed: ${rc}")
endif()
