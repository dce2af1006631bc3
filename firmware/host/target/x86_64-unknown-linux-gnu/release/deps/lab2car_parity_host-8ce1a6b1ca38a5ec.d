/work/main/firmware/host/target/x86_64-unknown-linux-gnu/release/deps/lab2car_parity_host-8ce1a6b1ca38a5ec.d: src/main.rs src/../../src/scenario.rs

/work/main/firmware/host/target/x86_64-unknown-linux-gnu/release/deps/lab2car_parity_host-8ce1a6b1ca38a5ec: src/main.rs src/../../src/scenario.rs

src/main.rs:
src/../../src/scenario.rs:
