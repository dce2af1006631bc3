/work/main/firmware/host/target/x86_64-unknown-linux-gnu/debug/deps/lab2car-e9ae368889c5adc3.d: /work/main/src/lib.rs /work/main/src/config.rs /work/main/src/frenet.rs /work/main/src/sketch.rs /work/main/src/spline/mod.rs /work/main/src/spline/arclength.rs /work/main/src/spline/banded.rs /work/main/src/spline/basis.rs /work/main/src/spline/fit.rs /work/main/src/status.rs /work/main/src/ffi/mod.rs

/work/main/firmware/host/target/x86_64-unknown-linux-gnu/debug/deps/liblab2car-e9ae368889c5adc3.rlib: /work/main/src/lib.rs /work/main/src/config.rs /work/main/src/frenet.rs /work/main/src/sketch.rs /work/main/src/spline/mod.rs /work/main/src/spline/arclength.rs /work/main/src/spline/banded.rs /work/main/src/spline/basis.rs /work/main/src/spline/fit.rs /work/main/src/status.rs /work/main/src/ffi/mod.rs

/work/main/firmware/host/target/x86_64-unknown-linux-gnu/debug/deps/liblab2car-e9ae368889c5adc3.rmeta: /work/main/src/lib.rs /work/main/src/config.rs /work/main/src/frenet.rs /work/main/src/sketch.rs /work/main/src/spline/mod.rs /work/main/src/spline/arclength.rs /work/main/src/spline/banded.rs /work/main/src/spline/basis.rs /work/main/src/spline/fit.rs /work/main/src/status.rs /work/main/src/ffi/mod.rs

/work/main/src/lib.rs:
/work/main/src/config.rs:
/work/main/src/frenet.rs:
/work/main/src/sketch.rs:
/work/main/src/spline/mod.rs:
/work/main/src/spline/arclength.rs:
/work/main/src/spline/banded.rs:
/work/main/src/spline/basis.rs:
/work/main/src/spline/fit.rs:
/work/main/src/status.rs:
/work/main/src/ffi/mod.rs:

# env-dep:CARGO_PKG_VERSION=0.1.0
