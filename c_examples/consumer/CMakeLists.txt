# An out-of-tree consumer of the installed lab2car package (CI builds it):
#   cmake -S c_examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.16)
project(lab2car_consumer LANGUAGES C CXX)
find_package(lab2car 0.1 REQUIRED)
add_executable(consumer_c main.c)
target_link_libraries(consumer_c PRIVATE lab2car::lab2car)
add_executable(consumer_cpp main.cpp)
target_compile_features(consumer_cpp PRIVATE cxx_std_17)
target_link_libraries(consumer_cpp PRIVATE lab2car::lab2car)
add_executable(consumer_shared main.c)
target_link_libraries(consumer_shared PRIVATE lab2car::lab2car_shared)
