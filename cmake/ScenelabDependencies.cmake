# Finds scenelab's dependencies, all from Debian 12 packages (scripts/setup-debian.sh).
# Public (in installed headers): Eigen, OpenCV core/imgproc, Boost headers (Boost.Graph), Threads.
# Private (compiled part only): PCL io/search/kdtree, GLPK, OpenCV imgcodecs.
#
# PCL: we ask only for the components we use. PCLConfig pulls in VTK for pcl_io, and VTK 9.1's
# config on Debian 12 links VTK::mpi to MPI::MPI_C. FindMPI creates MPI::MPI_C only when the C
# language is enabled and an MPI development package is installed, so the project enables C
# (project(... LANGUAGES C CXX)) and scripts/setup-debian.sh installs mpi-default-dev; without
# either, find_package(PCL) fails in VTK-targets.cmake ("MPI::MPI_C ... target was not found").
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Boost 1.74 REQUIRED)
find_package(GLPK REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io search kdtree features segmentation)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

set(SCENELAB_PUBLIC_OPENCV opencv_core opencv_imgproc)
set(SCENELAB_PRIVATE_LIBS pcl_common pcl_io pcl_search pcl_kdtree opencv_imgcodecs GLPK::GLPK
    nlohmann_json::nlohmann_json)
string(REPLACE " " ";" PCL_DEFINITIONS_LIST "${PCL_DEFINITIONS}")

# Baselines that benchmarks compare against (never linked into the library).
set(SCENELAB_BENCH_EXTRA_LIBS_segmentation pcl_features pcl_segmentation)
set(SCENELAB_TEST_EXTRA_LIBS_segmentation pcl_features pcl_segmentation)
