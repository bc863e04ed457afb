//! Solves a game under the traction limit for the `near-optimal` preset's robot on a surface and
//! prints `T*` at the paper's start: `VARIANT=a|b MU=0.3 NODES=.. SPEEDS=.. YAWS=..`.
use chauffeur::game::traction::*;
use std::time::Instant;

fn main() {
    let var = |k: &str, d: &str| std::env::var(k).unwrap_or_else(|_| d.to_string());
    let variant = if var("VARIANT", "a") == "b" { Variant::WheelForces } else { Variant::InstantTurn };
    let mut s = chauffeur::scenario::preset("near-optimal").expect("preset");
    s.surface.mu = var("MU", "0.3").parse().expect("MU");
    let mut limits = s.traction_limits(variant);
    limits.wheel_force *= var("FORCE_FACTOR", "1").parse::<f64>().expect("FORCE_FACTOR");
    limits.min_speed = var("VMIN", &limits.min_speed.to_string()).parse().expect("VMIN");
    let mut set = TractionSettings::preset(variant, TractionAccuracy::Standard);
    set.nodes = var("NODES", &set.nodes.to_string()).parse().expect("NODES");
    set.speed_nodes = var("SPEEDS", &set.speed_nodes.to_string()).parse().expect("SPEEDS");
    set.yaw_nodes = var("YAWS", &set.yaw_nodes.to_string()).parse().expect("YAWS");
    set.extent = var("EXTENT", &set.extent.to_string()).parse().expect("EXTENT");
    set.turn_samples = var("TURNS", &set.turn_samples.to_string()).parse().expect("TURNS");
    set.sl_courant = var("COURANT", &set.sl_courant.to_string()).parse().expect("COURANT");
    let t0 = Instant::now();
    let v = TractionValue::solve(variant, &limits, &set).expect("solve");
    println!(
        "{variant:?} mu {} nodes {} speeds {} yaws {}: T*(start) = {:.4} s  ({:.1} s, {} steps, final {:.2} s)",
        s.surface.mu,
        set.nodes,
        set.speed_nodes,
        set.yaw_nodes,
        v.value([-1.0, 0.0], 2.0, 0.0),
        t0.elapsed().as_secs_f64(),
        v.steps,
        v.final_time
    );
    // A fingerprint of the whole solution (to compare builds bit for bit).
    let bits = v.capture_time.iter().fold(0u64, |h, t| h.rotate_left(5) ^ t.to_bits());
    println!("fingerprint {bits:016x}");
    if var("PLAY", "0") == "1" {
        for p in v.play_out([-1.0, 0.0], 2.0, 0.0, 10.0).iter().step_by(4) {
            println!(
                "{:.2} z=({:.2},{:.2}) v={:.2} w={:.2} a={:.2} t+T={:.3}",
                p.t,
                p.x,
                p.y,
                p.speed,
                p.yaw_rate,
                p.accel,
                p.t + p.value
            );
        }
    }
}
