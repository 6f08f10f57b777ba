# Runs CMD with ARGS (a ;-list) and fails unless it exits non-zero.
execute_process(COMMAND ${CMD} ${ARGS} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit from ${CMD} ${ARGS}")
endif()
