// The built-in arms are constants of their URDF's DOF: using the UR5 as a 7-joint model is a
// compile error, not a run-time surprise.
fn main() {
    let _arm: robots::SerialChain<f64, 7> = robots::model::builtin::UR5;
}
