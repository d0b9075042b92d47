# End-to-end test of glossa-vowel-synth (run by ctest with -DPROGRAM=... -DWORK_DIR=...).
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# 1. The four vowels with 0.3 s of audio and the self-check: outputs present, formants ordered, the seed
#    000 orderings of Table 1 (over all four), every fitted vowel within 15 %.
execute_process(COMMAND "${PROGRAM}" --out "${WORK_DIR}/out" --duration 0.3 --check
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "glossa-vowel-synth --check failed (${rc}):\n${err}")
endif()
foreach(f formants.csv vowel_chart.svg area_functions.svg report.md a.wav a_area.csv a.vtu I_fit.wav I_fit.vtu
          schwa.wav U_fit.wav U_fit_area.csv U_fit.vtu)
  if(NOT EXISTS "${WORK_DIR}/out/${f}")
    message(FATAL_ERROR "missing output ${f}")
  endif()
endforeach()
file(STRINGS "${WORK_DIR}/out/formants.csv" lines)
list(LENGTH lines n)
if(NOT n EQUAL 9)
  message(FATAL_ERROR "formants.csv has ${n} lines, expected header + 8 rows (4 vowels, 2 sources)")
endif()

# 2. An unknown muscle in an activations file is an error naming the file, the line and the muscle.
file(WRITE "${WORK_DIR}/bad.txt" "# test\nGGP 0.2\nTONGUETIP 0.1\n")
execute_process(COMMAND "${PROGRAM}" --out "${WORK_DIR}/bad" --vowel a --no-fit --duration 0.1
                        --activations "${WORK_DIR}/bad.txt"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "an unknown muscle was accepted")
endif()
if(NOT err MATCHES "bad.txt:3:" OR NOT err MATCHES "TONGUETIP")
  message(FATAL_ERROR "error message does not name the file, line and muscle: ${err}")
endif()
message(STATUS "vowel_synth end-to-end test passed")
