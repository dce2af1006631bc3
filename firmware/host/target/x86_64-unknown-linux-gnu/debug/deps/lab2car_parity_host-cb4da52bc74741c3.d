/work/main/firmware/host/target/x86_64-unknown-linux-gnu/debug/deps/lab2car_parity_host-cb4da52bc74741c3.d: src/main.rs src/../../src/scenario.rs

/work/main/firmware/host/target/x86_64-unknown-linux-gnu/debug/deps/lab2car_parity_host-cb4da52bc74741c3: src/main.rs src/../../src/scenario.rs

src/main.rs:
src/../../src/scenario.rs:
