# nn/: modules, the NeRP networks, Adagrad, checkpoints. Depends on autograd and core.
file(GLOB NERP_NN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_nn STATIC ${NERP_NN_SOURCES})
target_link_libraries(nerp_nn PUBLIC nerp_autograd)
