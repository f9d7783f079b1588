# A project outside Serpentine's tree that finds the installed libraries and builds an
# illustration with them (docs/architecture.md, "Using the library"). CI configures it against
# `cmake --install build --prefix <dir>` and runs it on the demo scene.
cmake_minimum_required(VERSION 3.25)
project(serpentine_consumer LANGUAGES C CXX)
find_package(Serpentine 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE serpentine::pipeline)
