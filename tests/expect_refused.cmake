# expect_refused(needle args...): runs ${BIN} with bad input and the output
# flag ${OUT_FLAG} ${OUT}; the run must fail, its message name `needle`, and
# it must leave no output file (nor a half-written .part).
function(expect_refused needle)
  execute_process(COMMAND ${BIN} ${ARGN} ${OUT_FLAG} ${OUT} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${ARGN}: accepted")
  endif()
  string(FIND "${out}${err}" "${needle}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${ARGN}: the message does not name '${needle}': ${out}${err}")
  endif()
  if(EXISTS ${OUT} OR EXISTS ${OUT}.part)
    message(FATAL_ERROR "${ARGN}: left an output file")
  endif()
endfunction()
