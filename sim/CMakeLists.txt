# sim/: shapes, the Bullet world, scene sampler, camera, expert planner, datasets, the Panda.
# Depends on core; Bullet, HDF5 and OpenCV types stay inside sim/*.cpp (docs/design.md §3).
file(GLOB NERP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_sim STATIC ${NERP_SIM_SOURCES})
target_include_directories(nerp_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/nerp>)

# Debian's BulletConfig.cmake holds relative paths that do not resolve; its pkg-config files are
# correct. We use the double-precision build ("bullet-float64", which brings
# -DBT_USE_DOUBLE_PRECISION): the single-precision one's GJK stops ~0.7 mm short on curved shapes
# (ellipsoid vs box), the float64 one is exact to ~1e-8 m. Ray depth does not come from Bullet at
# all (sim/ray_intersect.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# PRIVATE: no Bullet type appears in a sim/ header, so users of nerp_sim never see Bullet headers
# (and never need BT_USE_DOUBLE_PRECISION).
target_link_libraries(nerp_sim PUBLIC nerp_core PRIVATE PkgConfig::BULLET)

# Dataset shards (sim/dataset_*.cpp only): HDF5's C API, PRIVATE like Bullet, so no HDF5 header
# reaches nerp_sim's users.
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(nerp_sim PRIVATE HDF5::HDF5)
# PNG pictures of problems (sim/problem_pictures.cpp only).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
target_link_libraries(nerp_sim PRIVATE ${OpenCV_LIBS})
target_include_directories(nerp_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
