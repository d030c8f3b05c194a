# Runs one golden-audio test (see SegueGolden.cmake): render, then compare or update.
string(REPLACE "|" ";" render_args "${ARGS}")
get_filename_component(out_dir ${OUTPUT} DIRECTORY)
file(MAKE_DIRECTORY ${out_dir})
execute_process(COMMAND ${SEGUE} render ${SCENE} -o ${OUTPUT} --bits 24 --quiet ${render_args}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "segue render ${SCENE} failed (exit ${rc})")
endif()
if(UPDATE)
  file(COPY_FILE ${OUTPUT} ${GOLDEN})
  message(STATUS "updated golden ${GOLDEN}")
  return()
endif()
execute_process(COMMAND ${SEGUE} compare ${GOLDEN} ${OUTPUT} --max-abs ${MAX_ABS} --min-snr-db ${MIN_SNR_DB}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OUTPUT} differs from ${GOLDEN} beyond max-abs ${MAX_ABS}, min SNR ${MIN_SNR_DB} dB (exit ${rc})")
endif()
