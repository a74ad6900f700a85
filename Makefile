# soil_dem top-level driver: make build | test | demo | bench | clean
# catkin needs Debian's python, so /usr/bin comes first on PATH for every recipe.
SHELL := /bin/bash
export PATH := /usr/bin:/bin:$(PATH)

BUILD_DIR  ?= build
BUILD_TYPE ?= Release
JOBS       ?= 2

.PHONY: all setup build test demo demo-cli bench clean

all: build

setup:
	bash scripts/setup.sh

# Configures only when the build folder has not been configured yet; after that CMake re-runs
# itself when a CMakeLists.txt changes or a source file appears (CONFIGURE_DEPENDS globs).
build: setup
	@if [ ! -f $(BUILD_DIR)/CMakeCache.txt ] || [ ! -f $(BUILD_DIR)/Makefile ]; then \
	  echo "cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)"; \
	  cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE); \
	fi
	cmake --build $(BUILD_DIR) -j$(JOBS)

# Builds the test executables, runs every registered catkin test (gtest, rostest) through ctest,
# then prints "N passed, M failed" from the JUnit files under $(BUILD_DIR)/test_results as the
# last line. Fails if a test failed or crashed, or if no test ran.
test: build
	cmake --build $(BUILD_DIR) --target tests -j$(JOBS)
	@rm -rf $(BUILD_DIR)/test_results $(BUILD_DIR)/Testing/Temporary/LastTestsFailed*.log
	@rc=0; (cd $(BUILD_DIR) && ctest --output-on-failure) || rc=$$?; \
	  /usr/bin/python3 scripts/test_summary.py $(BUILD_DIR)/test_results --ctest-rc $$rc \
	    --ctest-failed-log $(BUILD_DIR)/Testing/Temporary/LastTestsFailed.log

# The small dig through ROS (scripts/ros_demo.sh): roslaunch runs soil_dem_node headless with the
# demo trajectory publisher and rosbag recording, then prints the peak draft force, final fill,
# energy per volume and real-time factor, and names the bag and HDF5 files (out/demo/). Plot it
# with scripts/plot_log.py out/demo/dig.h5. The same dig without ROS: make demo-cli.
demo: build
	BUILD_DIR=$(BUILD_DIR) bash scripts/ros_demo.sh

demo-cli: build
	$(BUILD_DIR)/bin/soil_dem run config/scenes/small_dig.yaml --out out/demo-cli

bench: build
	bash bench/compare_peers.sh

clean:
	rm -rf $(BUILD_DIR)
