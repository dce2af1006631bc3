# Builds the lab2car C libraries with cargo and installs them as a CMake
# package and a pkg-config module:
#
#   cmake -S . -B build -DCMAKE_INSTALL_PREFIX=/opt/lab2car
#   cmake --build build
#   cmake --install build
#
# installs lib/liblab2car.a, lib/liblab2car.so, include/lab2car.h,
# include/lab2car.hpp, lib/pkgconfig/lab2car.pc and
# lib/cmake/lab2car/lab2car{Config,ConfigVersion}.cmake. A consumer then
# uses find_package(lab2car) and links lab2car::lab2car (static, with the
# native libraries it needs) or lab2car::lab2car_shared, or
# `pkg-config --cflags --libs [--static] lab2car`.
cmake_minimum_required(VERSION 3.16)
project(lab2car VERSION 0.1.0 LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_program(LAB2CAR_CARGO cargo REQUIRED)
set(LAB2CAR_CARGO_TARGET_DIR "${CMAKE_SOURCE_DIR}/target" CACHE PATH
    "cargo's target directory for the release build of lab2car-capi")
set(_lab2car_out "${LAB2CAR_CARGO_TARGET_DIR}/release")
set(_lab2car_static "${_lab2car_out}/liblab2car.a")
set(_lab2car_shared "${_lab2car_out}/liblab2car.so")

# The system libraries the Rust std inside the static library needs (from
# `cargo rustc -p lab2car-capi --release --crate-type staticlib -- --print
# native-static-libs` on Linux).
set(LAB2CAR_NATIVE_LIBS gcc_s util rt pthread m dl c)

add_custom_target(lab2car_cargo ALL
    COMMAND "${LAB2CAR_CARGO}" build --release -p lab2car-capi
            --target-dir "${LAB2CAR_CARGO_TARGET_DIR}"
    WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
    BYPRODUCTS "${_lab2car_static}" "${_lab2car_shared}"
    COMMENT "cargo build --release -p lab2car-capi"
    USES_TERMINAL)

install(FILES "${_lab2car_static}" "${_lab2car_shared}" DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES include/lab2car.h include/lab2car.hpp DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

# pkg-config: -llab2car links the shared library; --static adds the
# native libraries for the static one.
list(JOIN LAB2CAR_NATIVE_LIBS " -l" _lab2car_libs_private)
set(LAB2CAR_LIBS_PRIVATE "-l${_lab2car_libs_private}")
configure_file(cmake/lab2car.pc.in "${CMAKE_BINARY_DIR}/lab2car.pc" @ONLY)
install(FILES "${CMAKE_BINARY_DIR}/lab2car.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

configure_package_config_file(cmake/lab2carConfig.cmake.in
    "${CMAKE_BINARY_DIR}/lab2carConfig.cmake"
    INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/lab2car"
    PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/lab2carConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/lab2carConfig.cmake"
              "${CMAKE_BINARY_DIR}/lab2carConfigVersion.cmake"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/lab2car")
