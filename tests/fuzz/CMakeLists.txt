# Fuzz targets (issue 16): the safetensors reader, the config loader with overrides, the dataset
# manifest and shard checks, the PCD cloud reader (camera frames, issue 18). With NERP_FUZZ (clang; tools/fuzz.sh) each links libFuzzer and
# searches for inputs; otherwise each links standalone_main.cpp and ctest replays its seed
# corpus (tests/fuzz/corpus/<target>/), so every build, and the sanitizer pass, runs them.
set(NERP_FUZZ_TARGETS safetensors:nerp_core config:nerp_core dataset:nerp_sim pcd:nerp_graph)
foreach(entry ${NERP_FUZZ_TARGETS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  if(NOT TARGET ${lib})
    continue()
  endif()
  if(NERP_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp standalone_main.cpp)
    add_test(NAME fuzz.${name}.corpus
             COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${lib})
endforeach()
