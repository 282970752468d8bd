cmake_minimum_required(VERSION 3.18)
project(rt_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)

# RT_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer, for tests/sanitize.sh
# (docs/testing.md). Without pybind11's link-time optimisation (set before the module is
# made): a sanitized build is for finding bugs, and its LTO link alone took minutes.
option(RT_SANITIZE "build the core with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(RT_SANITIZE)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()

file(GLOB_RECURSE RT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ext/*.cpp)
pybind11_add_module(_core ${RT_CORE_SOURCES})
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ext)
target_link_libraries(_core PRIVATE embree Threads::Threads ${CMAKE_DL_LIBS})
# A portable, deterministic build: one baseline x86-64 level (x86-64-v2: SSE4.2 and POPCNT,
# which every x86-64 machine of the last decade has) and no floating-point contraction, so
# the same scene, seed and settings give the same bits on any such machine. RT_NATIVE=ON
# tunes for the building machine instead (faster, but its images may differ in the last bits).
option(RT_NATIVE "tune the core for the building machine's CPU (images may differ across machines)" OFF)
if(DEFINED ENV{RT_NATIVE} AND "$ENV{RT_NATIVE}" STREQUAL "1")
  set(RT_NATIVE ON)
endif()
target_compile_options(_core PRIVATE -O3 -Wall -Wextra -Wno-unused-parameter -ffp-contract=off)
if(RT_NATIVE)
  target_compile_options(_core PRIVATE -march=native)
else()
  target_compile_options(_core PRIVATE -march=x86-64-v2 -mtune=generic)
endif()
# The sanitizers: -O1 keeps the stacks readable; a UBSan report aborts (no recovery), so a
# test that hits one fails. Python must load the ASan runtime first: LD_PRELOAD=libasan.so.
if(RT_SANITIZE)
  set(RT_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_options(_core PRIVATE ${RT_SANITIZE_FLAGS} -O1 -g)
  target_link_options(_core PRIVATE ${RT_SANITIZE_FLAGS})
endif()
install(TARGETS _core LIBRARY DESTINATION raytracer)
