# `import incline`: the compiled module incline._incline plus the package's
# Python files, laid out as a package in the build tree (build/python) and
# installed to INCLINE_PYTHON_INSTALL_DIR.
pybind11_add_module(_incline NO_EXTRAS  # no LTO: the module is a thin layer, and LTO doubles its build
  src/module.cpp
  src/maps.cpp
  src/raycast.cpp
  src/localizer.cpp
  src/runs.cpp)
target_link_libraries(_incline PRIVATE
  incline::raycast incline::mapping incline::eval incline_warnings)
target_compile_definitions(_incline PRIVATE INCLINE_VERSION="${PROJECT_VERSION}")

set(INCLINE_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(_incline PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${INCLINE_PYTHON_BUILD_DIR}/incline)
set(incline_py_files incline/__init__.py incline/sweep/__init__.py incline/sweep/__main__.py
  incline/sweep/spec.py incline/sweep/tasks.py incline/sweep/results.py)
foreach(f IN LISTS incline_py_files)
  configure_file(${f} ${INCLINE_PYTHON_BUILD_DIR}/${f} COPYONLY)
endforeach()

# Debian's python3 looks in /usr/lib/python3/dist-packages (prefix /usr) and
# /usr/local/lib/python3.X/dist-packages (prefix /usr/local).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(incline_py_default lib/python3/dist-packages)
else()
  set(incline_py_default
      ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
set(INCLINE_PYTHON_INSTALL_DIR ${incline_py_default} CACHE STRING
    "Where `cmake --install` puts the incline package (relative to the prefix)")
install(TARGETS _incline LIBRARY DESTINATION ${INCLINE_PYTHON_INSTALL_DIR}/incline
        COMPONENT python)
foreach(f IN LISTS incline_py_files)
  get_filename_component(dir ${f} DIRECTORY)  # incline or incline/sweep
  install(FILES ${f} DESTINATION ${INCLINE_PYTHON_INSTALL_DIR}/${dir} COMPONENT python)
endforeach()
