# cmake -DCMD="prog;arg;..." -DPATTERN=regex -P expect_error.cmake
# Passes when the command exits non-zero without crashing (no signal, no
# internal error) and prints exactly one line on stderr matching PATTERN.
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a failure, got exit 0; stderr: ${err}")
endif()
if(NOT rc MATCHES "^[0-9]+$" OR rc EQUAL 3)
  message(FATAL_ERROR "crashed or internal error (${rc}): ${err}")
endif()
string(STRIP "${err}" e)
string(FIND "${e}" "\n" nl)
if(NOT nl EQUAL -1)
  message(FATAL_ERROR "more than one error line:\n${err}")
endif()
if(NOT e MATCHES "${PATTERN}")
  message(FATAL_ERROR "error line does not match '${PATTERN}': ${e}")
endif()
message(STATUS "ok (${rc}): ${e}")
