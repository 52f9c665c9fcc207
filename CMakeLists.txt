cmake_minimum_required(VERSION 3.20)
# C is enabled because find_package(HDF5 COMPONENTS C) needs it.
project(msnav VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The instruction-set level. The place layer is chaotic, so float rounding of another
# level changes trajectories: every build of one level gives the same numbers, and the
# default is the level the docs' numbers come from (x86-64-v3: AVX2 and FMA, every
# x86-64 server CPU since 2015). "native" is this machine's CPU (fastest here, numbers
# of its own); "portable" is plain x86-64. docs/numerics.md has the measured speeds.
set(MSNAV_ARCH "x86-64-v3" CACHE STRING "Instruction-set level: x86-64-v3 (default), native or portable")
set_property(CACHE MSNAV_ARCH PROPERTY STRINGS x86-64-v3 native portable)
option(MSNAV_BUILD_TESTS "Build the test suite" ON)
option(MSNAV_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-maybe-uninitialized)
if(MSNAV_ARCH STREQUAL "native")
  add_compile_options(-march=native)
elseif(MSNAV_ARCH STREQUAL "x86-64-v3")
  add_compile_options(-march=x86-64-v3)
elseif(NOT MSNAV_ARCH STREQUAL "portable")
  message(FATAL_ERROR "MSNAV_ARCH must be x86-64-v3, native or portable, not '${MSNAV_ARCH}'")
endif()
add_compile_definitions(MSNAV_ARCH="${MSNAV_ARCH}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

# The commit recorded in results, stamped at every build by src/app/version.cmake;
# -DMSNAV_GIT_COMMIT=... fixes it where there is no .git (containers).
set(MSNAV_GIT_COMMIT "" CACHE STRING "Commit to record when the source has no .git")
set(MSNAV_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/msnav_version.h)
add_custom_target(msnav_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DTEMPLATE=${CMAKE_SOURCE_DIR}/src/app/version.h.in
          -DOUTPUT=${MSNAV_VERSION_HEADER} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DMSNAV_ODE_VERSION=${ODE_VERSION} -DMSNAV_YAML_CPP_VERSION=${yaml-cpp_VERSION}
          -DFIXED_COMMIT=${MSNAV_GIT_COMMIT} -P ${CMAKE_SOURCE_DIR}/src/app/version.cmake
  BYPRODUCTS ${MSNAV_VERSION_HEADER}
  COMMENT "Stamping the git commit"
  VERBATIM)

# The neural model: Eigen only.
file(GLOB MODEL_SOURCES CONFIGURE_DEPENDS src/model/*.cpp)
add_library(msnav_model STATIC ${MODEL_SOURCES})
target_include_directories(msnav_model PUBLIC src)
target_link_libraries(msnav_model PUBLIC Eigen3::Eigen)

# The simulated robot and its worlds: ODE only.
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
add_library(msnav_sim STATIC ${SIM_SOURCES})
target_include_directories(msnav_sim PUBLIC src)
target_link_libraries(msnav_sim PUBLIC PkgConfig::ODE Threads::Threads)

# Where model and simulation meet: configs, trials, scheduling, results.
file(GLOB EXPERIMENT_SOURCES CONFIGURE_DEPENDS src/experiment/*.cpp)
add_library(msnav_experiment STATIC ${EXPERIMENT_SOURCES})
target_include_directories(msnav_experiment PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_include_directories(msnav_experiment SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(msnav_experiment PUBLIC msnav_model msnav_sim TBB::tbb yaml-cpp ${HDF5_C_LIBRARIES})
add_dependencies(msnav_experiment msnav_version)

file(GLOB APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
add_executable(msnav ${APP_SOURCES})
target_link_libraries(msnav PRIVATE msnav_experiment CLI11::CLI11)
add_dependencies(msnav msnav_version)

if(MSNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MSNAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
