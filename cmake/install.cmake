# `cmake --install build [--prefix P]`: nerp as a library (docs/design.md §15). Installs the
# nerp command, the module libraries with their headers (P/include/nerp/<module>/*.h, included
# as "plan/frame_session.h" like inside the tree), a CMake package (find_package(nerp) gives
# nerp::core ... nerp::plan), the shipped models and configs (P/share/nerp/), and the Python
# module (python/CMakeLists.txt).
include(CMakePackageConfigHelpers)
set(NERP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/nerp)
set(NERP_MODULES core autograd nn graph sim train plan)
foreach(module ${NERP_MODULES})
  set_target_properties(nerp_${module} PROPERTIES EXPORT_NAME ${module})
  add_library(nerp::${module} ALIAS nerp_${module})
  install(TARGETS nerp_${module} EXPORT nerpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${module}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/nerp/${module}
          FILES_MATCHING PATTERN "*.h")
endforeach()
# Eigen's vector alignment follows the instruction set: code that includes nerp's headers must
# be compiled with the same -march as nerp, or an Eigen member's layout differs across the call.
target_compile_options(nerp_core INTERFACE $<INSTALL_INTERFACE:-march=${NERP_ARCH}>)
# As for nerp's own executables (tools/CMakeLists.txt, graph/CMakeLists.txt): a consumer's object
# that instantiates an inline Eigen function out of line (aligned_malloc under -march=native)
# must not export it, or libpcl binds to it and frees its memory with std::free.
target_compile_options(nerp_graph INTERFACE
                       $<INSTALL_INTERFACE:-fvisibility=hidden -fvisibility-inlines-hidden>)
install(TARGETS nerp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nerp/models)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nerp/configs)
install(EXPORT nerpTargets NAMESPACE nerp:: DESTINATION ${NERP_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/nerpConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/nerpConfig.cmake
                              INSTALL_DESTINATION ${NERP_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/nerpConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/nerpConfig.cmake ${CMAKE_BINARY_DIR}/nerpConfigVersion.cmake
        DESTINATION ${NERP_INSTALL_CMAKEDIR})
