# Runs qrecover-reach on the shipped config and compares the table with the shipped one, byte
# for byte (cmake -E compare_files). Fails if either step fails.
file(REMOVE ${OUT})
execute_process(
  COMMAND ${REACH} --config ${CONFIG} --out ${OUT} --threads ${THREADS} --no-idling
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "qrecover-reach failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${SHIPPED} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "${OUT} differs from the shipped ${SHIPPED}: regenerate it with "
                      "qrecover-reach --config config/qrecoverd.toml")
endif()
message(STATUS "${OUT} equals ${SHIPPED}")
