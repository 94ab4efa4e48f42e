# graph/: segmentation of observed clouds, object features, alignment, the scene graph.
# Depends on core, PCL and OpenCV; PCL and OpenCV types stay inside graph/*.cpp, so both are
# PRIVATE and users of nerp_graph never compile their headers (docs/design.md §3).
file(GLOB NERP_GRAPH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nerp_graph STATIC ${NERP_GRAPH_SOURCES})
target_include_directories(nerp_graph PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/nerp>)

# Only the components used: the full PCL config drags in VTK (which needs MPI::MPI_C, hence the
# C language in the top-level project(), docs/design.md §13) and many more libraries.
find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree search sample_consensus segmentation)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
target_link_libraries(nerp_graph PUBLIC nerp_core PRIVATE pcl_common pcl_kdtree pcl_search
                                                   pcl_sample_consensus pcl_segmentation ${OpenCV_LIBS})
# graph/ply_cloud.cpp: PCL's PLY parser alone (libpcl_io_ply; pcl_io itself would bring ~30 VTK
# libraries into every binary).
find_library(NERP_PCL_IO_PLY_LIBRARY pcl_io_ply REQUIRED)
target_link_libraries(nerp_graph PRIVATE ${NERP_PCL_IO_PLY_LIBRARY})
# graph/pcd_cloud.cpp: PCD's binary_compressed data is LZF (Debian's liblzf, the algorithm PCL
# carries inside pcl_io).
find_package(liblzf REQUIRED)
target_link_libraries(nerp_graph PRIVATE liblzf::liblzf)
# SYSTEM: warnings inside PCL/OpenCV headers are not ours to fix.
target_include_directories(nerp_graph SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

# Debian's libpcl is built for baseline x86-64 (16-byte Eigen alignment). Code compiled with
# -march=native (AVX-512: 64-byte Eigen alignment, handmade aligned malloc) must not share Eigen
# or PCL objects with it: a PointCloud allocated on one side and freed on the other corrupts the
# heap. So the one file that touches PCL is compiled for baseline x86-64 like libpcl, and its
# interface (graph/pcl_clustering.h) passes only std::vector and raw floats.
if(NOT NERP_ARCH STREQUAL "x86-64")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/pcl_clustering.cpp PROPERTIES
                              COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
endif()
# The same mismatch through the dynamic linker: an executable that links our static libraries
# exports their weak inline Eigen functions (e.g. Eigen::internal::aligned_malloc, 64-byte
# handmade alignment under AVX-512) whenever libpcl also defines them, and libpcl then calls the
# executable's copy and frees its result with std::free ("double free or corruption" in RANSAC).
# Symbols of static libraries are not exported, so libpcl keeps its own.
target_link_options(nerp_graph INTERFACE "LINKER:--exclude-libs,ALL")
