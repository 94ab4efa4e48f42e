cmake_minimum_required(VERSION 3.20)
# C is enabled before any find_package(PCL) because Debian's VTK config needs MPI::MPI_C
# (docs/design.md §13).
project(nerp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Instruction set of nerp's own code (Eigen's kernels among it): native (this machine's CPU), or
# a portable level for binaries that must run on other machines: x86-64-v3 (AVX2 + FMA),
# x86-64-v2 (SSE4.2) or x86-64 (baseline). OpenBLAS picks its kernels at run time either way
# (core/gemm.h), so a portable build loses only where Eigen's kernel or scalar code runs
# (README "Performance": what it costs).
set(NERP_ARCH "native" CACHE STRING "-march= for nerp's code: native, x86-64-v3, x86-64-v2, x86-64")
set_property(CACHE NERP_ARCH PROPERTY STRINGS native x86-64-v3 x86-64-v2 x86-64)
if(NOT NERP_ARCH MATCHES "^(native|x86-64-v3|x86-64-v2|x86-64)$")
  message(FATAL_ERROR "NERP_ARCH=${NERP_ARCH}: expected native, x86-64-v3, x86-64-v2 or x86-64")
endif()
option(NERP_OPENMP "Use OpenMP so Eigen's GEMM runs on all cores" ON)
option(NERP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NERP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(NERP_FUZZ "Build only core, sim and the libFuzzer targets (clang; tools/fuzz.sh)" OFF)
option(NERP_PYTHON "Build the Python module nerp (pybind11; python/)" ON)
option(NERP_MPI "Run datagen across MPI processes when Open MPI is found (mpirun -np N nerp ...)" ON)
if(NERP_SANITIZE)
  set(NERP_PYTHON OFF)  # an ASan extension module needs the runtime preloaded into Python
endif()
if(NERP_PYTHON)
  # The libraries go into the Python extension module too. -fno-semantic-interposition keeps
  # GCC inlining and calling our functions directly, as in the position-independent executable
  # Debian's GCC builds anyway.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# GCC 12 reports false positives inside its own AVX-512 intrinsics when Eigen's kernels are
# inlined (-Wmaybe-uninitialized; -Warray-bounds on the masked 512-bit loads Eigen uses for a
# Vector3f) and inside std::string (-Wrestrict, GCC bug 105329); none points at our code, and
# they would bury our warnings.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-maybe-uninitialized -Wno-restrict -Wno-array-bounds)
endif()
add_compile_options(-march=${NERP_ARCH})
if(NERP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  # With ASan at -O1 (tools/sanitize.sh) GCC 12 also reports -Wuninitialized inside its own
  # AVX-512 intrinsics ("__Y = __Y", the intended undefined vector); none is in our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
# Eigen's own asserts are noise in Release; our ops check shapes themselves (in Release too).
add_compile_definitions($<$<CONFIG:Release>:EIGEN_NO_DEBUG>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 QUIET)
find_package(Threads REQUIRED)
if(NERP_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()

set(NERP_VERSION_STRING "${PROJECT_VERSION}")
include(GNUInstallDirs)

# Each module is one library; its CMakeLists lists what it may depend on (docs/design.md §3).
if(NERP_FUZZ)
  # The fuzz targets need only the readers' modules (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_subdirectory(core)
  add_subdirectory(sim)
  add_subdirectory(tests/fuzz)
  return()
endif()
foreach(module core autograd nn graph sim train plan)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(tools)
include(cmake/install.cmake)

if(NERP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NERP_PYTHON)
  add_subdirectory(python)
endif()
