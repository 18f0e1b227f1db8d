# Every dependency is a Debian package (scripts/setup installs them).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # the frames' PNG encoder (src/io/png_writer.cpp)
find_package(yaml-cpp REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(NLopt REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(doctest REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)
pkg_check_modules(LIBRAW REQUIRED IMPORTED_TARGET libraw_r)  # camera RAW files (src/io/raw.cpp)

# Debian's per-module OpenCV -dev packages ship no CMake config (only the heavy libopencv-dev
# meta package does), so the few modules we use are found directly.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(_m core imgproc imgcodecs photo)
  find_library(OpenCV_${_m}_LIBRARY NAMES opencv_${_m} REQUIRED)
  add_library(opencv::${_m} UNKNOWN IMPORTED)
  set_target_properties(opencv::${_m} PROPERTIES
    IMPORTED_LOCATION ${OpenCV_${_m}_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${OpenCV_INCLUDE_DIR})
endforeach()
