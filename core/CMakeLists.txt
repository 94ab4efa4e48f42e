# core/: the bottom layer. Depends on Eigen, yaml-cpp, nlohmann-json, and (PRIVATE, inside
# core/png.cpp only) OpenCV's PNG codec.
file(GLOB NERP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_core STATIC ${NERP_CORE_SOURCES})
target_include_directories(nerp_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/nerp>)
target_link_libraries(nerp_core PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
                                       Threads::Threads)
if(NERP_OPENMP)
  target_link_libraries(nerp_core PUBLIC OpenMP::OpenMP_CXX)
endif()
# core/gemm.cpp: OpenBLAS, PRIVATE (only gemm.cpp includes cblas.h). Debian ships it in three
# variants behind the alternatives system; nerp names the one it means by path (OpenMP's when
# nerp uses OpenMP, so one thread setting governs Eigen and OpenBLAS alike; the serial one
# otherwise) so that a machine's alternatives choice cannot change its threads or its bytes.
if(NERP_OPENMP)
  set(NERP_OPENBLAS_VARIANT openblas-openmp)
else()
  set(NERP_OPENBLAS_VARIANT openblas-serial)
endif()
set(NERP_OPENBLAS_HINT ${CMAKE_LIBRARY_ARCHITECTURE}/${NERP_OPENBLAS_VARIANT})
find_path(NERP_CBLAS_INCLUDE_DIR cblas.h PATHS /usr/include/${NERP_OPENBLAS_HINT}
          NO_DEFAULT_PATH REQUIRED)
find_library(NERP_OPENBLAS_LIBRARY openblas PATHS /usr/lib/${NERP_OPENBLAS_HINT}
             NO_DEFAULT_PATH REQUIRED)
target_include_directories(nerp_core SYSTEM PRIVATE ${NERP_CBLAS_INCLUDE_DIR})
target_link_libraries(nerp_core PRIVATE ${NERP_OPENBLAS_LIBRARY})
# core/distributed.cpp: MPI (issue 20), the only file that includes mpi.h, PRIVATE. NERP_MPI: ON
# when Open MPI is found (tools/install-deps.sh installs it), OFF builds a one-process nerp.
if(NERP_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(NERP_MPI AND MPI_CXX_FOUND)
  target_link_libraries(nerp_core PRIVATE MPI::MPI_CXX)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/distributed.cpp PROPERTIES
                              COMPILE_DEFINITIONS NERP_WITH_MPI)
  message(STATUS "nerp: MPI ${MPI_CXX_VERSION} (mpirun -np N nerp ...)")
  set(NERP_USES_MPI ON CACHE INTERNAL "nerp_core links MPI (cmake/nerpConfig.cmake.in)")
else()
  message(STATUS "nerp: without MPI (one process per job)")
  set(NERP_USES_MPI OFF CACHE INTERNAL "nerp_core links MPI (cmake/nerpConfig.cmake.in)")
endif()
# core/png.cpp: the one PNG writer (encode in memory, then atomic_write).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
target_link_libraries(nerp_core PRIVATE ${OpenCV_LIBS})
target_include_directories(nerp_core SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Only log.cpp sees the version and revision: a PUBLIC definition would recompile every file of
# every module whenever the git revision changes (each commit). The revision is read at build
# time (cmake/git_rev.cmake writes generated/nerp_git_rev.h only when it changed).
set(NERP_GIT_REV_HEADER ${CMAKE_BINARY_DIR}/generated/nerp_git_rev.h)
add_custom_target(nerp_git_rev
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${NERP_GIT_REV_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_rev.cmake
  BYPRODUCTS ${NERP_GIT_REV_HEADER}
  COMMENT "git revision for nerp's version string")
add_dependencies(nerp_core nerp_git_rev)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/log.cpp PROPERTIES
                            COMPILE_DEFINITIONS "NERP_VERSION=\"${NERP_VERSION_STRING}\""
                            OBJECT_DEPENDS ${NERP_GIT_REV_HEADER})
target_include_directories(nerp_core PRIVATE ${CMAKE_BINARY_DIR}/generated)
