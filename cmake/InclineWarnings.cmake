# incline_warnings: an INTERFACE target that carries the project's warning
# flags. Internal targets link it PRIVATE; exported targets never expose it.
add_library(incline_warnings INTERFACE)
target_compile_options(incline_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wconversion -Wshadow
    -Wno-sign-conversion>
  $<$<AND:$<BOOL:${INCLINE_WARNINGS_AS_ERRORS}>,$<CXX_COMPILER_ID:GNU,Clang>>:-Werror>)
