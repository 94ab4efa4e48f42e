# train/: training loops, checkpoints and resume, validation metrics, the train-step benchmark.
file(GLOB NERP_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_train STATIC ${NERP_TRAIN_SOURCES})
target_link_libraries(nerp_train PUBLIC nerp_nn)
