# plan/: Algorithm 1 (the NeRP planner), perception glue (render -> segment -> align -> graph),
# baselines, ablation switches, executors (teleport; the Panda: grasp, IK, MPPI), the
# evaluation harness and the alignment benchmark. Depends on nn, graph, sim and core; not on
# train (an observation flows sim -> graph -> plan, nets load through nn/net_config.h).
file(GLOB NERP_PLAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_plan STATIC ${NERP_PLAN_SOURCES})
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
target_link_libraries(nerp_plan PUBLIC nerp_graph nerp_nn nerp_sim nerp_core
                                PRIVATE ${OpenCV_LIBS})
target_include_directories(nerp_plan PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/nerp>)
target_include_directories(nerp_plan SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# SuiteSparse CHOLMOD factorises the MPPI noise's banded precision matrix (plan/smooth_noise).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(nerp_plan SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(nerp_plan PRIVATE ${CHOLMOD_LIBRARY})
# plan/panda_pictures.cpp writes the Panda's frames as an MJPG video too (OpenCV videoio).
target_compile_definitions(nerp_plan PRIVATE NERP_WITH_VIDEOIO)
