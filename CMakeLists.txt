cmake_minimum_required(VERSION 3.16)
# C is enabled as well as C++ because FindHDF5 needs a C compiler to query the HDF5 wrappers.
project(soil_dem C CXX)

# ---------------------------------------------------------------------------------------------
# Build settings
# ---------------------------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Debug, Release, RelWithDebInfo, MinSizeRel)" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release is -O3 (GCC/Clang already default to "-O3 -DNDEBUG"; stated here so it does not depend
# on the toolchain's defaults or on a catkin workspace's cache).
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(SOIL_DEM_NATIVE "Compile for the build machine's CPU (-march=native)" ON)

add_compile_options(-Wall -Wextra)
# No contraction of a * b + c into fused multiply-adds across the code's own roundings: with GCC's
# default (-ffp-contract=fast) the compiler fuses differently in each instantiation of a kernel, so
# a run that books its energy terms parted from the same run that does not after a few hundred
# steps (test Determinism.ObservingTheEnergyDoesNotChangeTheRun), and moving code changed results.
# Measured cost: 2 % on the settle benchmark (bench/ab_settle.sh, 4 pairs, 2026-12-17 14:50 UTC),
# 6 % on the small dig (bench/ab_dig.sh, 2 pairs at 2 threads, 15:30 UTC).
add_compile_options(-ffp-contract=off)
if(SOIL_DEM_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SOIL_DEM_HAVE_MARCH_NATIVE)
  if(SOIL_DEM_HAVE_MARCH_NATIVE)
    # Applies to every target of this package, so that all translation units agree on the Eigen
    # vectorisation (mixed -march settings across objects are an ODR/ABI hazard with Eigen).
    add_compile_options(-march=native)
  endif()
endif()
# Debian's KDL is built for baseline x86-64 (16-byte Eigen alignment) and exports Eigen template
# instances; an AVX build would assume 32/64-byte alignment for the same symbols. Pinning Eigen's
# alignment to 16 bytes keeps the two ABI-compatible (the engine's hot data is unaligned Vec3
# anyway), and hidden inline symbols stop our Eigen instances from interposing KDL's.
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
add_compile_options(-fvisibility-inlines-hidden -fno-math-errno)

# ---------------------------------------------------------------------------------------------
# Dependencies
# ---------------------------------------------------------------------------------------------
# ROS adapter (src/ros/): it is built only when src/ros/*.cpp exist, and only then are the ROS
# components searched for, so that the engine, the CLI and their tests build without ROS
# packages. Edit SOIL_DEM_ROS_COMPONENTS as the node gains dependencies; catkin_package() fails
# unless each of them is also a <depend> in package.xml.
file(GLOB SOIL_DEM_ROS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/*.cpp)
set(SOIL_DEM_ROS_COMPONENTS
  roscpp
  roslib
  rosgraph_msgs
  std_msgs
  std_srvs
  geometry_msgs
  sensor_msgs
  trajectory_msgs
  visualization_msgs
  diagnostic_msgs
  tf2_ros
  urdf
  message_generation
)
if(SOIL_DEM_ROS_SOURCES)
  set(SOIL_DEM_BUILD_ROS ON)
  find_package(catkin REQUIRED COMPONENTS ${SOIL_DEM_ROS_COMPONENTS})
  # The node's own messages (msg/, srv/): fill and energy reports, the step service.
  add_message_files(DIRECTORY msg)
  add_service_files(DIRECTORY srv)
  generate_messages(DEPENDENCIES std_msgs)
else()
  set(SOIL_DEM_BUILD_ROS OFF)
  find_package(catkin REQUIRED)
endif()

find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED)
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(assimp REQUIRED)
find_package(NLopt REQUIRED)   # calibration's derivative-free optimiser (libnlopt-dev)

if(TARGET yaml-cpp::yaml-cpp)          # yaml-cpp >= 0.8
  set(SOIL_DEM_YAML_CPP yaml-cpp::yaml-cpp)
elseif(TARGET yaml-cpp)                # yaml-cpp 0.6 / 0.7 (Debian bookworm)
  set(SOIL_DEM_YAML_CPP yaml-cpp)
else()
  set(SOIL_DEM_YAML_CPP ${YAML_CPP_LIBRARIES})
endif()
if(HDF5_C_LIBRARIES)
  set(SOIL_DEM_HDF5_LIBRARIES ${HDF5_C_LIBRARIES})
else()
  set(SOIL_DEM_HDF5_LIBRARIES ${HDF5_LIBRARIES})
endif()
if(HDF5_C_INCLUDE_DIRS)
  set(SOIL_DEM_HDF5_INCLUDE_DIRS ${HDF5_C_INCLUDE_DIRS})
else()
  set(SOIL_DEM_HDF5_INCLUDE_DIRS ${HDF5_INCLUDE_DIRS})
endif()

if(SOIL_DEM_BUILD_ROS)
  set(SOIL_DEM_CATKIN_DEPENDS ${SOIL_DEM_ROS_COMPONENTS})
  list(REMOVE_ITEM SOIL_DEM_CATKIN_DEPENDS message_generation)
  list(APPEND SOIL_DEM_CATKIN_DEPENDS message_runtime)
else()
  set(SOIL_DEM_CATKIN_DEPENDS "")
endif()
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES soil_dem_engine
  CATKIN_DEPENDS ${SOIL_DEM_CATKIN_DEPENDS}
  DEPENDS EIGEN3
)

# ---------------------------------------------------------------------------------------------
# Engine library: no ROS dependency of any kind
# ---------------------------------------------------------------------------------------------
file(GLOB SOIL_DEM_ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/engine/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/engine/*/*.cpp)
if(NOT SOIL_DEM_ENGINE_SOURCES)
  message(FATAL_ERROR "soil_dem: no engine sources found (src/engine/*.cpp, src/engine/*/*.cpp)")
endif()
add_library(soil_dem_engine ${SOIL_DEM_ENGINE_SOURCES})
target_include_directories(soil_dem_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(soil_dem_engine SYSTEM PUBLIC ${SOIL_DEM_HDF5_INCLUDE_DIRS})
target_compile_definitions(soil_dem_engine PUBLIC ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
target_link_libraries(soil_dem_engine PUBLIC
  Eigen3::Eigen
  ${SOIL_DEM_YAML_CPP}
  ${SOIL_DEM_HDF5_LIBRARIES}
  OpenMP::OpenMP_CXX)
target_link_libraries(soil_dem_engine PRIVATE urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES} assimp::assimp NLopt::nlopt)

# ---------------------------------------------------------------------------------------------
# Command-line tool `soil_dem` (run, check, bench, ...)
# ---------------------------------------------------------------------------------------------
file(GLOB SOIL_DEM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
if(NOT SOIL_DEM_CLI_SOURCES)
  message(FATAL_ERROR "soil_dem: no command-line tool sources found (src/cli/*.cpp)")
endif()
add_executable(soil_dem ${SOIL_DEM_CLI_SOURCES})
target_link_libraries(soil_dem PRIVATE soil_dem_engine)
target_compile_definitions(soil_dem PRIVATE SOIL_DEM_SWEEP_RUNNER="${CMAKE_CURRENT_SOURCE_DIR}/scripts/sweep_runner.py")
# Standalone build (cmake -S . -B build): the tool lands at build/bin/soil_dem. Inside a catkin
# workspace it stays in the package's devel lib folder, where rosrun finds it.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set_target_properties(soil_dem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

# ---------------------------------------------------------------------------------------------
# ROS adapter: library soil_dem_ros from src/ros/*.cpp; every src/ros/<name>_node.cpp is the main
# of an executable <name>_node (soil_dem_node, demo_trajectory_node) (built only when src/ros/*.cpp
# exist, see above)
# ---------------------------------------------------------------------------------------------
if(SOIL_DEM_BUILD_ROS)
  file(GLOB SOIL_DEM_NODE_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/*_node.cpp)
  set(SOIL_DEM_ROS_LIB_SOURCES ${SOIL_DEM_ROS_SOURCES})
  if(SOIL_DEM_NODE_MAINS)
    list(REMOVE_ITEM SOIL_DEM_ROS_LIB_SOURCES ${SOIL_DEM_NODE_MAINS})
  endif()
  if(SOIL_DEM_ROS_LIB_SOURCES)
    add_library(soil_dem_ros ${SOIL_DEM_ROS_LIB_SOURCES})
    target_include_directories(soil_dem_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
    target_link_libraries(soil_dem_ros PUBLIC soil_dem_engine ${catkin_LIBRARIES})
    add_dependencies(soil_dem_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
    install(TARGETS soil_dem_ros
      ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
      LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
      RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
  endif()
  foreach(_main ${SOIL_DEM_NODE_MAINS})
    get_filename_component(_exe ${_main} NAME_WE)
    add_executable(${_exe} ${_main})
    target_include_directories(${_exe} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
    if(TARGET soil_dem_ros)
      target_link_libraries(${_exe} PRIVATE soil_dem_ros)
    else()
      target_link_libraries(${_exe} PRIVATE soil_dem_engine ${catkin_LIBRARIES})
    endif()
    add_dependencies(${_exe} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
    install(TARGETS ${_exe} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
    list(APPEND SOIL_DEM_NODE_TARGETS ${_exe})
  endforeach()
endif()

# ---------------------------------------------------------------------------------------------
# Install
# ---------------------------------------------------------------------------------------------
install(TARGETS soil_dem_engine
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS soil_dem RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/soil_dem/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
foreach(_dir config launch urdf msg srv)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_dir})
    install(DIRECTORY ${_dir} DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} PATTERN "README.md" EXCLUDE)
  endif()
endforeach()

# ---------------------------------------------------------------------------------------------
# Tests (built by the `tests` target, run by `run_tests` / ctest; see `make test`)
# ---------------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  # gtest unit and physics tests of the engine: one executable from test/engine/*.cpp
  file(GLOB SOIL_DEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/engine/*.cpp)
  if(SOIL_DEM_TEST_SOURCES)
    # The tests run from a scratch folder in the build tree, so that any relative output they
    # write lands there and never in the source tree.
    set(SOIL_DEM_TEST_WORKDIR ${CMAKE_CURRENT_BINARY_DIR}/test_work)
    file(MAKE_DIRECTORY ${SOIL_DEM_TEST_WORKDIR})
    catkin_add_gtest(soil_dem_engine_tests ${SOIL_DEM_TEST_SOURCES}
      WORKING_DIRECTORY ${SOIL_DEM_TEST_WORKDIR})
    if(TARGET soil_dem_engine_tests)
      target_link_libraries(soil_dem_engine_tests soil_dem_engine)
      # A test file may define its own main(); otherwise gtest_main provides it (a static
      # archive member is linked only when main is still undefined).
      if(TARGET GTest::gtest_main)
        target_link_libraries(soil_dem_engine_tests GTest::gtest_main)
      elseif(TARGET GTest::Main)
        target_link_libraries(soil_dem_engine_tests GTest::Main)
      endif()
      target_compile_definitions(soil_dem_engine_tests PRIVATE
        SOIL_DEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
        SOIL_DEM_CLI="$<TARGET_FILE:soil_dem>")
      # tests may run the command-line tool, so it is built before them
      add_dependencies(soil_dem_engine_tests soil_dem)
    endif()
    # The tests run OpenMP as the tools do (core/openmp_policy.h): beside another busy process a
    # spinning barrier made a two-thread test 150x slower (Sleep.RunsAreBitIdenticalAtAFixedThreadCount,
    # 152 s against under 1 s, 2026-12-22).
    if(TEST _ctest_${PROJECT_NAME}_gtest_soil_dem_engine_tests)
      set_tests_properties(_ctest_${PROJECT_NAME}_gtest_soil_dem_engine_tests PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")
    endif()
  else()
    message(STATUS "soil_dem: no gtest sources in test/engine/")
  endif()

  # rostest integration tests of the node: every test/ros/*.test launch file
  file(GLOB SOIL_DEM_ROSTESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/*.test)
  if(SOIL_DEM_ROSTESTS)
    find_package(rostest REQUIRED)
    # A test/ros/<name>.test runs the gtest executable <name> built from test/ros/<name>.cpp
    # (the test launch file starts the nodes under test beside it).
    foreach(_launch ${SOIL_DEM_ROSTESTS})
      get_filename_component(_name ${_launch} NAME_WE)
      set(_source ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/${_name}.cpp)
      if(EXISTS ${_source})
        add_rostest_gtest(${_name} ${_launch} ${_source})
        target_include_directories(${_name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
        target_link_libraries(${_name} soil_dem_ros ${catkin_LIBRARIES})
        target_compile_definitions(${_name} PRIVATE SOIL_DEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
        add_dependencies(${_name} ${SOIL_DEM_NODE_TARGETS} ${PROJECT_NAME}_generate_messages_cpp)
      else()
        add_rostest(${_launch} DEPENDENCIES ${SOIL_DEM_NODE_TARGETS})
      endif()
    endforeach()
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# Benchmarks: bench/<name>.cpp -> soil_dem_bench_<name> (Google Benchmark; never run as tests)
# ---------------------------------------------------------------------------------------------
file(GLOB SOIL_DEM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(SOIL_DEM_BENCH_SOURCES)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    foreach(_src ${SOIL_DEM_BENCH_SOURCES})
      get_filename_component(_name ${_src} NAME_WE)
      # bench/ros_*.cpp measure the ROS adapter and need it.
      if(_name MATCHES "^ros_" AND NOT TARGET soil_dem_ros)
        continue()
      endif()
      add_executable(soil_dem_bench_${_name} ${_src})
      target_link_libraries(soil_dem_bench_${_name} PRIVATE soil_dem_engine benchmark::benchmark)
      if(_name MATCHES "^ros_")
        target_link_libraries(soil_dem_bench_${_name} PRIVATE soil_dem_ros)
      endif()
      if(TARGET benchmark::benchmark_main)   # used only if the file has no BENCHMARK_MAIN()
        target_link_libraries(soil_dem_bench_${_name} PRIVATE benchmark::benchmark_main)
      endif()
      if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
        set_target_properties(soil_dem_bench_${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
      endif()
    endforeach()
  else()
    message(STATUS "soil_dem: Google Benchmark not found, bench/*.cpp are not built")
  endif()
endif()
