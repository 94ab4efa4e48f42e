# train/: samples from datasets, training loops, checkpoints and resume, validation metrics,
# curve plots, the train-step benchmark. OpenCV (PNG plots) stays inside curve_plot.cpp.
file(GLOB NERP_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_train STATIC ${NERP_TRAIN_SOURCES})
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
target_link_libraries(nerp_train PUBLIC nerp_nn nerp_sim nerp_graph PRIVATE ${OpenCV_LIBS})
target_include_directories(nerp_train SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
