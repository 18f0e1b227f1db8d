cmake_minimum_required(VERSION 3.25)
project(relight-pipeline VERSION 0.1.0 DESCRIPTION "Image-based relighting pipeline" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(RELIGHT_WERROR "Treat compiler warnings as errors" OFF)
option(RELIGHT_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(RELIGHT_FAULT_INJECTION "Compile the fault-injection hooks used by crash tests" ON)
option(RELIGHT_BUILD_TESTS "Build the test suite" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(RelightDependencies)

# Warnings and sanitizers apply to every target of this project (not to the dependencies).
add_library(relight_options INTERFACE)
target_compile_options(relight_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(RELIGHT_WERROR)
  target_compile_options(relight_options INTERFACE -Werror)
endif()
if(RELIGHT_SANITIZE)
  target_compile_options(relight_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(relight_options INTERFACE -fsanitize=address,undefined)
endif()
if(RELIGHT_FAULT_INJECTION)
  target_compile_definitions(relight_options INTERFACE RELIGHT_FAULT_INJECTION=1)
endif()
target_compile_definitions(relight_options INTERFACE
  RELIGHT_VERSION="${PROJECT_VERSION}"
  RELIGHT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(relight_options INTERFACE ${CMAKE_SOURCE_DIR}/src)

# One static library per area; links encode the one-way dependencies of DESIGN.md:
#   cli -> core, manifest, stages, synth; manifest, stages, synth -> io -> math -> base; core -> base
function(relight_area name)
  cmake_parse_arguments(A "" "" "DEPS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  if(_src)
    add_library(relight_${name} STATIC ${_src})
    target_link_libraries(relight_${name} PUBLIC relight_options ${A_DEPS})
  else()  # an area with headers only (so far)
    add_library(relight_${name} INTERFACE)
    target_link_libraries(relight_${name} INTERFACE relight_options ${A_DEPS})
  endif()
endfunction()

add_subdirectory(src)
if(RELIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
