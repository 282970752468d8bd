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
# OpenVDB for .vdb grids (Debian's libopenvdb-dev; its headers include Boost's and its
# FindOpenVDB.cmake asks for Boost iostreams: libboost-iostreams-dev).
list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB
     /usr/local/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

# RT_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer, for tests/sanitize.sh
# (docs/testing.md). Without pybind11's link-time optimisation (set before the module is
# made): a sanitized build is for finding bugs, and its LTO link alone took minutes.
option(RT_SANITIZE "build the core with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(RT_SANITIZE)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()

file(GLOB_RECURSE RT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ext/*.cpp)
# media/vdb_file.cpp, the one file that includes OpenVDB's headers, is compiled on its own
# (an object library linked into the module), so OpenVDB's definitions and include paths
# reach no other file: their compile lines, and so their code, are as without it.
set(RT_VDB_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/ext/media/vdb_file.cpp)
list(REMOVE_ITEM RT_CORE_SOURCES ${RT_VDB_SOURCE})
add_library(rt_vdb OBJECT ${RT_VDB_SOURCE})
# Default visibility: OpenVDB's headers define template statics (a tree type's name, set
# once) that must be the library's own objects; hidden copies in the module left
# openvdb::initialize() reading a null name.
set_target_properties(rt_vdb PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rt_vdb PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ext)
target_link_libraries(rt_vdb PRIVATE OpenVDB::openvdb)
pybind11_add_module(_core ${RT_CORE_SOURCES})
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ext)
target_link_libraries(_core PRIVATE rt_vdb embree Threads::Threads ${CMAKE_DL_LIBS})
# A portable, deterministic build: one baseline x86-64 level (x86-64-v2: SSE4.2 and POPCNT,
# which every x86-64 machine of the last decade has) and no floating-point contraction, so
# the same scene, seed and settings give the same bits on any such machine. RT_NATIVE=ON
# tunes for the building machine instead (faster, but its images may differ in the last bits).
option(RT_NATIVE "tune the core for the building machine's CPU (images may differ across machines)" OFF)
if(DEFINED ENV{RT_NATIVE} AND "$ENV{RT_NATIVE}" STREQUAL "1")
  set(RT_NATIVE ON)
endif()
foreach(target _core rt_vdb)
  target_compile_options(${target} PRIVATE -O3 -Wall -Wextra -Wno-unused-parameter -ffp-contract=off)
  if(RT_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  else()
    target_compile_options(${target} PRIVATE -march=x86-64-v2 -mtune=generic)
  endif()
endforeach()
# The reader only copies values (no arithmetic), and OpenVDB's templates at -O3 took twice
# the compile time of -O1 (54 s against 26 s of CPU), so it is built at -O1.
target_compile_options(rt_vdb PRIVATE -O1)
# The sanitizers: -O1 keeps the stacks readable; a UBSan report aborts (no recovery), so a
# test that hits one fails. Python must load the ASan runtime first: LD_PRELOAD=libasan.so.
if(RT_SANITIZE)
  set(RT_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_options(_core PRIVATE ${RT_SANITIZE_FLAGS} -O1 -g)
  target_compile_options(rt_vdb PRIVATE ${RT_SANITIZE_FLAGS} -O1 -g)
  target_link_options(_core PRIVATE ${RT_SANITIZE_FLAGS})
endif()
install(TARGETS _core LIBRARY DESTINATION raytracer)
