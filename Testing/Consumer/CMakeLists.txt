# A stand-alone project that uses meray the way a downstream user would:
#   cmake -S Testing/Consumer -B <dir> -Dmeray_DIR=<meray build or prefix>/lib/cmake/meray
# It is configured, built and run by the ConsumerBuildTree/ConsumerInstallTree tests (RunConsumer.cmake).

# Same minimum as meray itself.
cmake_minimum_required(VERSION 3.13)
# C as well as C++: VTK's package config needs the C compiler for some of its dependency checks.
project(meray_consumer LANGUAGES C CXX)

# meray's headers (and VTK's with them) are used with C++17.
set(CMAKE_CXX_STANDARD 17)
# Fail rather than compile with an older standard.
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The point of the test: the package config must find VTK by itself and provide meray::Filters.
find_package(meray REQUIRED)
# Show which meray was found (build tree or install prefix) in the test log.
message(STATUS "consumer: meray ${meray_VERSION} from ${meray_DIR}")

# The tiny program.
add_executable(consumer consumer.cxx)
# Only meray::Filters: its public VTK dependencies come along transitively.
target_link_libraries(consumer PRIVATE meray::Filters)
