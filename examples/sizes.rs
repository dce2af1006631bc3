//! Prints the sizes of the caller-owned structs (bytes), for the README and C users.
fn main() {
    use std::mem::size_of;
    println!("l2c_params       {}", size_of::<lab2car::Params>());
    println!("l2c_sketch       {}", size_of::<lab2car::Sketch>());
    println!("l2c_baseline     {}", size_of::<lab2car::Baseline>());
    println!(
        "l2c_obstacle     {} (one prediction; the caller's array holds up to L2C_MAX_OBSTACLES = {})",
        size_of::<lab2car::obstacles::Obstacle>(),
        lab2car::config::L2C_MAX_OBSTACLES
    );
    println!(
        "l2c_maneuver     {}",
        size_of::<lab2car::maneuver::Maneuver>()
    );
    println!(
        "l2c_workspace    {}",
        size_of::<lab2car::ffi::WorkspaceStorage>()
    );
    println!("l2c_input        {}", size_of::<lab2car::ffi::PlanInput>());
}
