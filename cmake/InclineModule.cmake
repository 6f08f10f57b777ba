# incline_add_module(NAME SOURCES...): the library target of one top-level
# folder, `incline_<NAME>` aliased `incline::<NAME>`, with its public headers in
# include/, the project's warnings (not exported), and install rules.
function(incline_add_module name)
  set(target incline_${name})
  add_library(${target} ${ARGN})
  add_library(incline::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:incline_warnings>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  if(INCLINE_SANITIZE)
    # A sanitized static library needs the sanitizer's runtime wherever it
    # is linked, an installed consumer's program included.
    target_link_options(${target} INTERFACE $<INSTALL_INTERFACE:-fsanitize=${INCLINE_SANITIZE}>)
  endif()
  install(TARGETS ${target} EXPORT inclineTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
