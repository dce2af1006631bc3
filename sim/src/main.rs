//! `lab2car-sim`: the closed-loop evaluation (README's main job).
fn main() {
    println!("lab2car-sim: skeleton");
}
