# The nerp command line: one file per subcommand, each thin over the libraries.
file(GLOB NERP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(nerp ${NERP_CLI_SOURCES})
target_include_directories(nerp PRIVATE ${CMAKE_SOURCE_DIR})
foreach(lib nerp_core nerp_autograd nerp_nn nerp_graph nerp_sim nerp_train nerp_plan)
  if(TARGET ${lib})
    target_link_libraries(nerp PRIVATE ${lib})
    string(TOUPPER ${lib} LIBDEF)
    target_compile_definitions(nerp PRIVATE HAVE_${LIBDEF}=1)
  endif()
endforeach()
# nerp serve's HTTP edge (tools/cli/serve.cpp) and `nerp bench serve`'s client: Debian's
# libcpp-httplib-dev, a compiled library whose header must see the same feature macros.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(nerp PRIVATE PkgConfig::HTTPLIB)
if(CLI11_FOUND)
  target_link_libraries(nerp PRIVATE CLI11::CLI11)
endif()
# Nothing of the executable's own objects may be exported: an inline Eigen function that one of
# them instantiates out of line (e.g. Eigen::internal::aligned_malloc, 64-byte handmade alignment
# under -march=native) would otherwise be exported because libpcl references it, and libpcl
# would call it and free the result with std::free (see graph/CMakeLists.txt).
target_compile_options(nerp PRIVATE -fvisibility=hidden -fvisibility-inlines-hidden)
