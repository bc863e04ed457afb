//! Runs the traction-optimal pursuer from the paper's start: `MU=0.3 VARIANT=a|b NODES=.. SPEEDS=.. YAWS=.. EXTENT=.. COURANT=..`, or
//! `GAME=game.npz` (a saved game).
use chauffeur::control::feedback::IoController;
use chauffeur::control::traction_optimal::TractionOptimalPlay;
use chauffeur::frame::Point;
use chauffeur::game::traction::*;
use chauffeur::sim::Simulation;
use std::sync::Arc;

fn main() {
    let mu: f64 = std::env::var("MU").unwrap_or_else(|_| "0.3".into()).parse().expect("MU");
    let mut s = chauffeur::scenario::preset("near-optimal").expect("preset");
    s.surface.mu = mu;
    let env = |k: &str, d: f64| std::env::var(k).map(|v| v.parse().expect(k)).unwrap_or(d);
    s.pursuer.gains.speed_pole = env("SPEED_POLE", s.pursuer.gains.speed_pole);
    s.pursuer.gains.yaw_rate_pole = env("YAW_POLE", s.pursuer.gains.yaw_rate_pole);
    let variant =
        if std::env::var("VARIANT").as_deref() == Ok("b") { Variant::WheelForces } else { Variant::InstantTurn };
    let limits = s.traction_limits(variant);
    let mut set = TractionSettings::preset(variant, TractionAccuracy::Coarse);
    set.nodes = env("NODES", set.nodes as f64) as usize;
    set.speed_nodes = env("SPEEDS", set.speed_nodes as f64) as usize;
    set.yaw_nodes = env("YAWS", set.yaw_nodes as f64) as usize;
    set.extent = env("EXTENT", set.extent);
    set.sl_courant = env("COURANT", set.sl_courant);
    // GAME=path.npz: a saved game (`chauffeur value --game traction`) instead of solving.
    let v = match std::env::var("GAME") {
        Ok(path) => TractionValue::from_npz(&std::fs::read(path).expect("GAME")).expect("a saved traction game"),
        Err(_) => TractionValue::solve(variant, &limits, &set).expect("solve"),
    };
    let t_star = v.value(chauffeur::plan::reduced_start(&s), 2.0, 0.0);
    let controller =
        IoController { model: s.controller_model(), gains: s.pursuer.gains, torque_limit: s.pursuer.torque_limit };
    let players = TractionOptimalPlay::new(controller, Arc::new(v), s.start.speed, None);
    let (plant, x0) = chauffeur::plan::slip_plant(&s);
    let mut sim = Simulation::new(
        plant,
        players,
        chauffeur::plan::settings(&s),
        x0.to_array(),
        Point::new(s.start.evader[0], s.start.evader[1]),
    );
    let r = sim.run(&mut ());
    println!("mu {mu}: T* {t_star:.3} s, captured {:?}", r.capture_time());
}
