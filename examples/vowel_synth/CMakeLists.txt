# glossa-vowel-synth: muscle activations -> tongue FEM -> airway -> area function -> sound (issue 9).
# Everything but main.cpp goes into a static library so that the tests (tests/examples) can call the
# sequence, spectrogram and model code directly.
file(GLOB vowel_synth_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM vowel_synth_sources "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
add_library(glossa_vowel_synth_core STATIC ${vowel_synth_sources})
target_include_directories(glossa_vowel_synth_core PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(glossa_vowel_synth_core PUBLIC glossa::vocal_tract glossa::acoustics glossa::inverse)
glossa_set_warnings(glossa_vowel_synth_core)

add_executable(glossa-vowel-synth main.cpp)
target_link_libraries(glossa-vowel-synth PRIVATE glossa_vowel_synth_core)
glossa_set_warnings(glossa-vowel-synth)
install(TARGETS glossa-vowel-synth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(GLOSSA_BUILD_TESTS)
  # End-to-end: the four vowels with Table 1 and fitted activations and 0.3 s of audio; the program's
  # --check verifies the outputs, the formant orderings and the fit's 15 % band; the script
  # also checks that an unknown muscle in --activations fails naming the file and line.
  add_test(NAME examples.vowel_synth
    COMMAND ${CMAKE_COMMAND}
      -DPROGRAM=$<TARGET_FILE:glossa-vowel-synth>
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/test-output
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_vowel_synth_test.cmake)
  set_tests_properties(examples.vowel_synth PROPERTIES LABELS "examples" TIMEOUT 300)

  # The same chain on the real ArtiSynth tongue (--model artisynth): Table 1 /a/ and /ɪ/, --check.
  if(EXISTS "${GLOSSA_DATA_DIR}/artisynth-tongue/tongue.node")
    add_test(NAME examples.vowel_synth_artisynth
      COMMAND glossa-vowel-synth --model artisynth "${GLOSSA_DATA_DIR}/artisynth-tongue" --vowel a,I --no-fit
              --duration 0.3 --out ${CMAKE_CURRENT_BINARY_DIR}/artisynth-output --check)
    set_tests_properties(examples.vowel_synth_artisynth PROPERTIES LABELS "examples" TIMEOUT 300)
  endif()
  # A missing data folder fails before anything is built, naming the folder.
  add_test(NAME examples.vowel_synth_artisynth_missing_data
    COMMAND glossa-vowel-synth --model artisynth /nonexistent/artisynth-tongue --out
            ${CMAKE_CURRENT_BINARY_DIR}/artisynth-missing)
  set_tests_properties(examples.vowel_synth_artisynth_missing_data PROPERTIES LABELS "examples"
    PASS_REGULAR_EXPRESSION "data folder '/nonexistent/artisynth-tongue' not found")
  if(NOT EXISTS "${GLOSSA_DATA_DIR}/artisynth-tongue/tongue.node")
    message(STATUS "examples.vowel_synth_artisynth not added: no ArtiSynth data in ${GLOSSA_DATA_DIR}")
  endif()

  # Tests of this program's own code, in tests/examples/vowel_synth/ (a folder the generic
  # tests/examples/*_test.cpp globs do not see): *_test.cpp -> vowel_synth_tests (label "examples"),
  # *_slowtest.cpp -> vowel_synth_slow_tests (label "examples-slow"), both linking the core library.
  include(GoogleTest)
  set(vowel_synth_tests_dir "${PROJECT_SOURCE_DIR}/tests/examples/vowel_synth")
  file(GLOB vowel_synth_test_sources CONFIGURE_DEPENDS "${vowel_synth_tests_dir}/*_test.cpp")
  file(GLOB vowel_synth_slow_test_sources CONFIGURE_DEPENDS "${vowel_synth_tests_dir}/*_slowtest.cpp")
  if(vowel_synth_test_sources)
    glossa_add_test_executable(vocal_tract vowel_synth_tests "examples" ${vowel_synth_test_sources})
    target_link_libraries(vowel_synth_tests PRIVATE glossa_vowel_synth_core)
  endif()
  if(vowel_synth_slow_test_sources)
    glossa_add_test_executable(vocal_tract vowel_synth_slow_tests "examples-slow" ${vowel_synth_slow_test_sources})
    target_link_libraries(vowel_synth_slow_tests PRIVATE glossa_vowel_synth_core)
  endif()

  # --sequence end to end: a short /a/ -> /I/ utterance with --check (files, WAV length, formant tracks
  # from the first vowel's static formants to the second's), and argument errors naming the item.
  add_test(NAME examples.vowel_synth_sequence
    COMMAND ${CMAKE_COMMAND}
      -DPROGRAM=$<TARGET_FILE:glossa-vowel-synth>
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/sequence-test-output
      -P ${vowel_synth_tests_dir}/run_sequence_test.cmake)
  set_tests_properties(examples.vowel_synth_sequence PROPERTIES LABELS "examples" TIMEOUT 300)
endif()
