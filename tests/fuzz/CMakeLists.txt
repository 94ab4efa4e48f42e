# Fuzz targets (issue 16): the safetensors reader, the config loader with overrides, the dataset
# manifest and shard checks, the PCD cloud reader (camera frames, issue 18). With NERP_FUZZ (clang; tools/fuzz.sh) each links libFuzzer and
# searches for inputs; otherwise each links standalone_main.cpp and ctest replays its seed
# corpus (tests/fuzz/corpus/<target>/), so every build, and the sanitizer pass, runs them.
set(NERP_FUZZ_TARGETS safetensors:nerp_core config:nerp_core dataset:nerp_sim pcd:nerp_core)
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
  # Only the shared libraries a reader calls: nerp_core's OpenCV (its PNG codec) would load
  # liblapack and the system's libblas.so.3, an OpenBLAS variant whose libopenblas.so.0 has the
  # soname of the serial one the fuzz build links, and the process dies at start ("undefined
  # symbol: sgemv_thread_n").
  target_link_options(fuzz_${name} PRIVATE "LINKER:--as-needed")
endforeach()
# The PCD reader alone (graph/pcd_cloud.cpp needs core and LZF only): the rest of nerp_graph
# brings PCL and OpenCV, whose LAPACK/BLAS would meet the serial OpenBLAS of the fuzz build.
if(TARGET fuzz_pcd)
  find_package(liblzf REQUIRED)
  target_sources(fuzz_pcd PRIVATE ${CMAKE_SOURCE_DIR}/graph/pcd_cloud.cpp)
  target_link_libraries(fuzz_pcd PRIVATE liblzf::liblzf)
endif()
