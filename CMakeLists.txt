cmake_minimum_required(VERSION 3.25)

project(mbk
  VERSION 0.1.0
  DESCRIPTION "mbk - markerless biomechanics kit: header-only C++20 toolkit"
  HOMEPAGE_URL "https://example.invalid/mbk"
  LANGUAGES CXX)

include(CMakeDependentOption)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Tests, benchmarks and the CLI are only offered when mbk is the top-level project, so a consumer
# that add_subdirectory()s mbk gets the library targets and nothing else (as Eigen does).
cmake_dependent_option(MBK_BUILD_TESTS "Build the Catch2 tests" ON "PROJECT_IS_TOP_LEVEL" OFF)
cmake_dependent_option(MBK_BUILD_EXAMPLES "Build the examples and the mbk CLI" ON "PROJECT_IS_TOP_LEVEL" OFF)
cmake_dependent_option(MBK_BUILD_BENCH "Build the Google Benchmark suite" OFF "PROJECT_IS_TOP_LEVEL" OFF)
cmake_dependent_option(MBK_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF "PROJECT_IS_TOP_LEVEL" OFF)
option(MBK_WITH_XTENSOR "Provide mbk::xtensor when xtensor is found" ON)
option(MBK_WITH_OPENCV "Provide mbk::opencv when OpenCV >= 4.5 is found" ON)
option(MBK_WITH_CERES "Provide mbk::ceres when Ceres >= 2.1 is found" ON)
option(MBK_WARNINGS_AS_ERRORS "Treat warnings in project code as errors" OFF)
option(MBK_SANITIZE "Build project code with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MBK_INSTALL "Generate the install rules" ${PROJECT_IS_TOP_LEVEL})

option(MBK_USE_CCACHE "Compile through ccache when it is installed" ON)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

# ccache, when present, lets the CI's two configurations (and several checkouts on one machine)
# share identical compilations. CCACHE_BASEDIR makes the cache keys independent of where the
# checkout lives; CCACHE_NOHASHDIR ignores the build directory (no -g in the shared presets).
if(MBK_USE_CCACHE AND PROJECT_IS_TOP_LEVEL AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(MBK_CCACHE ccache)
  if(MBK_CCACHE)
    get_filename_component(mbk_ccache_base "${PROJECT_SOURCE_DIR}/.." ABSOLUTE)
    set(CMAKE_CXX_COMPILER_LAUNCHER /usr/bin/env "CCACHE_BASEDIR=${mbk_ccache_base}" CCACHE_NOHASHDIR=1
        CCACHE_SLOPPINESS=include_file_mtime,include_file_ctime "${MBK_CCACHE}")
  endif()
endif()
include(MbkCompilerOptions)

# ---------------------------------------------------------------------------------------------
# Dependencies. Required: Eigen (core) and the header-only parsers of mbk::io. Optional backends
# are looked up QUIETLY and skipped with a message when absent: never a configure failure.
# ---------------------------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus 3.0 REQUIRED)
find_package(pugixml 1.11 REQUIRED)
find_package(ZLIB REQUIRED)

set(MBK_HAVE_XTENSOR OFF)
if(MBK_WITH_XTENSOR)
  find_package(xtensor 0.24 QUIET)
  if(xtensor_FOUND)
    set(MBK_HAVE_XTENSOR ON)
  else()
    message(STATUS "mbk: xtensor not found, mbk::xtensor is skipped")
  endif()
endif()

set(MBK_HAVE_OPENCV OFF)
if(MBK_WITH_OPENCV)
  find_package(OpenCV 4.5 QUIET COMPONENTS core imgproc calib3d imgcodecs videoio)
  if(OpenCV_FOUND)
    set(MBK_HAVE_OPENCV ON)
  else()
    message(STATUS "mbk: OpenCV >= 4.5 not found, mbk::opencv is skipped")
  endif()
else()
  message(STATUS "mbk: MBK_WITH_OPENCV=OFF, mbk::opencv is skipped")
endif()

set(MBK_HAVE_CERES OFF)
if(MBK_WITH_CERES)
  find_package(Ceres 2.1 QUIET)
  if(Ceres_FOUND)
    set(MBK_HAVE_CERES ON)
  else()
    message(STATUS "mbk: Ceres >= 2.1 not found, mbk::ceres is skipped")
  endif()
else()
  message(STATUS "mbk: MBK_WITH_CERES=OFF, mbk::ceres is skipped")
endif()

# ---------------------------------------------------------------------------------------------
# Library targets: header-only INTERFACE libraries with an ALIAS equal to the exported name.
# Headers are assigned by folder: include/mbk/{io,xtensor,opencv,ceres}/ belong to their
# component, everything else under include/mbk/ is core (Eigen only).
# ---------------------------------------------------------------------------------------------
set(MBK_INCLUDE_DIR "${PROJECT_SOURCE_DIR}/include")
file(GLOB_RECURSE MBK_ALL_HEADERS CONFIGURE_DEPENDS "${MBK_INCLUDE_DIR}/mbk/*.hpp")
set(MBK_CORE_HEADERS ${MBK_ALL_HEADERS})
foreach(component io xtensor opencv ceres)
  set(MBK_${component}_HEADERS ${MBK_ALL_HEADERS})
  list(FILTER MBK_${component}_HEADERS INCLUDE REGEX "/include/mbk/${component}/")
  list(FILTER MBK_CORE_HEADERS EXCLUDE REGEX "/include/mbk/${component}/")
endforeach()

function(mbk_add_component name)
  cmake_parse_arguments(ARG "" "" "HEADERS;DEPENDS" ${ARGN})
  add_library(mbk_${name} INTERFACE)
  add_library(mbk::${name} ALIAS mbk_${name})
  set_target_properties(mbk_${name} PROPERTIES EXPORT_NAME ${name})
  target_sources(mbk_${name} INTERFACE FILE_SET HEADERS BASE_DIRS "${MBK_INCLUDE_DIR}" FILES ${ARG_HEADERS})
  target_compile_features(mbk_${name} INTERFACE cxx_std_20)
  target_link_libraries(mbk_${name} INTERFACE ${ARG_DEPENDS})
  set_property(GLOBAL APPEND PROPERTY MBK_COMPONENTS ${name})
endfunction()

mbk_add_component(core HEADERS ${MBK_CORE_HEADERS} DEPENDS Eigen3::Eigen)
target_compile_definitions(mbk_core INTERFACE
  MBK_VERSION_MAJOR=${PROJECT_VERSION_MAJOR} MBK_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  MBK_VERSION_PATCH=${PROJECT_VERSION_PATCH})

mbk_add_component(io HEADERS ${MBK_io_HEADERS}
  DEPENDS mbk::core nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus pugixml::pugixml ZLIB::ZLIB)

if(MBK_HAVE_XTENSOR)
  mbk_add_component(xtensor HEADERS ${MBK_xtensor_HEADERS} DEPENDS mbk::core xtensor)
endif()
if(MBK_HAVE_OPENCV)
  # mbk::opencv reads image folders (io::natural_less orders them), hence the io dependency.
  mbk_add_component(opencv HEADERS ${MBK_opencv_HEADERS}
    DEPENDS mbk::core mbk::io opencv_core opencv_imgproc opencv_calib3d opencv_imgcodecs opencv_videoio)
  # ChArUco boards need the contrib aruco module (Debian: libopencv-contrib-dev); without it
  # mbk/opencv/charuco_detection.hpp compiles and reports charuco_status::aruco_unavailable.
  if(TARGET opencv_aruco)
    target_link_libraries(mbk_opencv INTERFACE opencv_aruco)
    message(STATUS "mbk: OpenCV aruco module found, ChArUco boards enabled")
  endif()
endif()
if(MBK_HAVE_CERES)
  mbk_add_component(ceres HEADERS ${MBK_ceres_HEADERS} DEPENDS mbk::core Ceres::ceres)
endif()

get_property(MBK_COMPONENTS GLOBAL PROPERTY MBK_COMPONENTS)
message(STATUS "mbk ${PROJECT_VERSION}: components ${MBK_COMPONENTS}")

# Path of the shared real data used by tests and benchmarks (never copied into the repo).
# Normalised (no "..") so that every checkout next to the same shared/ folder compiles the test
# sources with the same definition, and ccache reuses their objects across checkouts.
get_filename_component(mbk_default_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(MBK_SHARED_DATA_DIR "${mbk_default_shared_data}" CACHE PATH
    "Folder with the shared reference data (tests skip when it is absent)")

if(MBK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(MBK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MBK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MBK_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---------------------------------------------------------------------------------------------
# Install and export: one export set per component so that a missing optional dependency only
# affects its own component (mp-units' rule: the core never gains a third-party dependency).
# ---------------------------------------------------------------------------------------------
if(MBK_INSTALL)
  set(MBK_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/mbk")
  foreach(component IN LISTS MBK_COMPONENTS)
    install(TARGETS mbk_${component} EXPORT mbk-${component}-targets FILE_SET HEADERS)
    install(EXPORT mbk-${component}-targets NAMESPACE mbk:: DESTINATION "${MBK_CMAKE_DIR}")
  endforeach()
  configure_package_config_file(cmake/mbk-config.cmake.in
    "${PROJECT_BINARY_DIR}/mbk-config.cmake" INSTALL_DESTINATION "${MBK_CMAKE_DIR}")
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/mbk-config-version.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/mbk-config.cmake" "${PROJECT_BINARY_DIR}/mbk-config-version.cmake"
    DESTINATION "${MBK_CMAKE_DIR}")
  install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/mbk" OPTIONAL)
endif()
