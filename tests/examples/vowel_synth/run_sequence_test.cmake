# End-to-end test of glossa-vowel-synth --sequence (ctest runs it with -DPROGRAM=... -DWORK_DIR=...).
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

# 1. Malformed sequences fail at once (before the model is built) with a message naming the item.
foreach(case "a:0.3,,I:0.3|item 2 is empty"
             "a:0.3,e:0.3|item 2 ('e:0.3'): unknown vowel 'e'"
             "a:0.3,I:long|item 2 ('I:long'): duration 'long' is not a number"
             "a:-1|item 1 ('a:-1'): duration -1 s is outside"
             "a0.3|item 1 ('a0.3'): expected vowel:seconds")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 sequence)
  list(GET parts 1 expected)
  execute_process(COMMAND "${PROGRAM}" --out "${WORK_DIR}/bad" --no-fit --sequence "${sequence}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "--sequence '${sequence}' was accepted")
  endif()
  string(FIND "${err}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "--sequence '${sequence}': error does not say '${expected}': ${err}")
  endif()
  if(EXISTS "${WORK_DIR}/bad/formants.csv")
    message(FATAL_ERROR "--sequence '${sequence}': outputs were written before the error")
  endif()
endforeach()
execute_process(COMMAND "${PROGRAM}" --out "${WORK_DIR}/bad" --sequence "a:0.1" --activations "${WORK_DIR}/x.txt"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "cannot be combined")
  message(FATAL_ERROR "--sequence with --activations: ${err}")
endif()

# 2. A short /a/ -> /I/ utterance with Table 1 postures; the program's --check verifies the files, the WAV
#    length (sum of the durations at 44.1 kHz), finite and non-silent audio, one CSV row per FEM step, the
#    track starting at /a/'s static formants and ending within 15 % of /I/'s and closer to /I/ than to /a/.
execute_process(COMMAND "${PROGRAM}" --out "${WORK_DIR}/out" --no-fit --duration 0.1 --sequence "a:0.1,I:0.12"
                        --check
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "glossa-vowel-synth --sequence --check failed (${rc}):\n${err}")
endif()
foreach(f sequence.wav sequence_areas.csv sequence_formants.csv sequence_spectrogram.svg sequence.md
          formants.csv a.wav I.wav)
  if(NOT EXISTS "${WORK_DIR}/out/${f}")
    message(FATAL_ERROR "missing output ${f}")
  endif()
endforeach()
# 0.22 s at 5 ms: 44 FEM steps, plus the start row and the header.
file(STRINGS "${WORK_DIR}/out/sequence_formants.csv" rows)
list(LENGTH rows n)
if(NOT n EQUAL 46)
  message(FATAL_ERROR "sequence_formants.csv has ${n} lines, expected 46")
endif()
# F2 of /I/ above F2 of /a/: the last row's F2 exceeds the first row's.
list(GET rows 1 first)
list(GET rows -1 last)
string(REPLACE "," ";" first "${first}")
string(REPLACE "," ";" last "${last}")
list(GET first 2 f2_first)
list(GET last 2 f2_last)
if(NOT f2_last GREATER f2_first)
  message(FATAL_ERROR "F2 at the end (${f2_last} Hz) is not above F2 at the start (${f2_first} Hz)")
endif()
file(READ "${WORK_DIR}/out/sequence_spectrogram.svg" svg LIMIT 4000)
if(NOT svg MATCHES "data:image/png;base64,iVBORw0KGgo")
  message(FATAL_ERROR "sequence_spectrogram.svg does not embed a PNG")
endif()
message(STATUS "vowel_synth --sequence end-to-end test passed (first F2 ${f2_first} Hz, last ${f2_last} Hz)")
