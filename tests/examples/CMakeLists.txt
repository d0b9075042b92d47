# Tests of the example programs and of the embedded vocal tract they share (label "examples").
# examples/CMakeLists.txt normally adds examples/common; until it does, bring the target in here.
if(NOT TARGET glossa_vocal_tract)
  add_subdirectory("${PROJECT_SOURCE_DIR}/examples/common" "${PROJECT_BINARY_DIR}/examples/common")
endif()

file(GLOB examples_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
list(REMOVE_ITEM examples_test_sources "${CMAKE_CURRENT_SOURCE_DIR}/artisynth_model_test.cpp")  # own block below
glossa_add_test_executable(vocal_tract examples_tests "examples" ${examples_test_sources})

# Tests that run FEM solves of the whole tongue (seconds each) carry the label "examples-slow".
file(GLOB examples_slow_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_slowtest.cpp")
if(examples_slow_test_sources)
  glossa_add_test_executable(vocal_tract examples_slow_tests "examples-slow" ${examples_slow_test_sources})
endif()

# The vowel synthesizer's real-anatomy model (--model artisynth): compiled from examples/vowel_synth with
# its own executable; six FEM solves of the ArtiSynth tongue, ≈ 7 s CPU in Release (skips without
# ../shared/data).
glossa_add_test_executable(vocal_tract artisynth_model_tests "examples"
  "${CMAKE_CURRENT_SOURCE_DIR}/artisynth_model_test.cpp"
  "${PROJECT_SOURCE_DIR}/examples/vowel_synth/artisynth_model.cpp"
  "${PROJECT_SOURCE_DIR}/examples/vowel_synth/vowel_model.cpp")
target_include_directories(artisynth_model_tests PRIVATE "${PROJECT_SOURCE_DIR}/examples/vowel_synth")
target_link_libraries(artisynth_model_tests PRIVATE glossa::acoustics)
