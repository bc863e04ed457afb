//! The named scenarios: the paper's three stages and an open-loop turn.

use super::*;

/// The names of the presets, with a one-line description each.
pub const PRESETS: &[(&str, &str)] = &[
    ("open-loop-turn", "open-loop torques on μ = 0.3: accelerate, turn hard enough to slide, straighten"),
    ("classical", "Stage 1: the classical Homicidal Chauffeur, both players optimal (paper: 8.7 s)"),
    ("feedback", "Stage 2: the slipping robot on μ = 0.3 follows the guidance by I/O linearization (paper: 10.12 s)"),
    ("near-optimal", "Stage 3: extremum seeking of the lateral traction in the curve on μ = 0.3 (paper: 6.8 s)"),
    (
        "traction-aware",
        "Beyond the paper: Stage 3 guided by the game for the turn its model says the surface gives, against the evader of that game",
    ),
    (
        "traction-optimal",
        "Beyond the paper: the slipping robot plays the optimal play of the game under its traction limit (it brakes to turn), against that game's optimal evader",
    ),
];

fn describe(name: &str) -> String {
    PRESETS.iter().find(|p| p.0 == name).map(|p| p.1).unwrap_or_default().to_string()
}

/// A preset scenario by name.
pub fn preset(name: &str) -> Option<Scenario> {
    match name {
        "open-loop-turn" => Some(open_loop_turn()),
        "classical" => Some(classical()),
        "feedback" => Some(feedback()),
        "near-optimal" => Some(near_optimal()),
        "traction-aware" => Some(traction_aware()),
        "traction-optimal" => Some(traction_optimal()),
        _ => None,
    }
}

fn open_loop_turn() -> Scenario {
    Scenario {
        name: "open-loop-turn".into(),
        description: describe("open-loop-turn"),
        start: Start { pursuer: [0.0, 0.0], heading: 0.0, speed: 0.0, evader: [40.0, 40.0] },
        pursuer: PursuerSpec {
            schedule: Some(TorqueTable {
                t: vec![0.0, 2.0, 2.0, 2.9, 2.9, 6.0],
                tau1: vec![0.8, 0.8, 1.24, 1.24, 0.3, 0.3],
                tau2: vec![0.8, 0.8, 0.0, 0.0, 0.3, 0.3],
            }),
            ..PursuerSpec::default()
        },
        evader: EvaderSpec {
            speed: 0.0,
            policy: EvaderPolicyKind::Fixed,
            heading: 0.0,
            game: EvaderGame::Faced,
            schedule: None,
        },
        game: GameSpec { time_limit: 6.0, ..GameSpec::default() },
        ..Scenario::default()
    }
}

/// Stage 1 (Section VI): pursuer at (0, 1) heading +y, evader at (0, 0); w1 = 2 m/s,
/// w2 = 0.5 m/s, l = 0.5 m, R = 2 m; both optimal.
fn classical() -> Scenario {
    Scenario {
        name: "classical".into(),
        description: describe("classical"),
        pursuer: PursuerSpec { kind: PursuerKind::Classical, ..PursuerSpec::default() },
        // The paper's evader: 0.5 m/s, optimal, against the game the pursuer faces.
        evader: EvaderSpec { policy: EvaderPolicyKind::Optimal, ..EvaderSpec::default() },
        ..Scenario::default()
    }
}

/// Stage 2 (Section VI): the paper's robot on μ = 0.3 at the Stage 1 start, rolling at the
/// desired speed (the paper gives no initial speed: starting as the Stage 1 pursuer does makes
/// the stages differ only in the pursuer's model), torques
/// bounded by 1.24 N·m, desired speed 2 m/s; the evader plays the optimal evasion against the
/// pursuer's actual pose.
fn feedback() -> Scenario {
    Scenario {
        name: "feedback".into(),
        description: describe("feedback"),
        start: Start { speed: 2.0, ..Start::default() },
        pursuer: PursuerSpec { kind: PursuerKind::Feedback, ..PursuerSpec::default() },
        // The paper's evader: 0.5 m/s, optimal, against the game the pursuer faces.
        evader: EvaderSpec { policy: EvaderPolicyKind::Optimal, ..EvaderSpec::default() },
        ..Scenario::default()
    }
}

/// Stage 3 (Section VI): as Stage 2, with the near-optimal pursuer; `|F3r|` by the rule
/// 1.14·μ·M·g, which gives the paper's 57 N on μ = 0.3 (57.03 N) and scales with the surface;
/// `λ` and `α` as in `NearOptimalGains`.
fn near_optimal() -> Scenario {
    let mut s = feedback();
    s.name = "near-optimal".into();
    s.description = describe("near-optimal");
    s.pursuer.kind = PursuerKind::NearOptimal;
    s
}

/// The `near-optimal` robot, surface and start, with the traction-optimal pursuer: Stage 2's
/// controller with faster poles, 40 rad/s on both speed and yaw rate (the speed settles on the
/// game's acceleration in `1/(2p)` = 12.5 ms). Measured from the paper's start (yaw moment
/// first): a speed pole of 10 rad/s captures 0.037 s later on μ = 0.2 and up to 0.016 s later on
/// 0.3–1.0, 60 rad/s gains under 0.01 s, and a yaw-rate pole of 60 rad/s is slower on μ ≥ 0.5.
/// (With each wheel clipped on its own, the first form, the default 5 and 10 rad/s captured
/// 0.37 s later on μ = 0.3.)
fn traction_optimal() -> Scenario {
    let mut s = near_optimal();
    s.name = "traction-optimal".into();
    s.description = describe("traction-optimal");
    s.pursuer.kind = PursuerKind::TractionOptimal;
    s.pursuer.gains.speed_pole = 40.0;
    s.pursuer.gains.yaw_rate_pole = 40.0;
    s
}

fn traction_aware() -> Scenario {
    let mut s = near_optimal();
    s.name = "traction-aware".into();
    s.description = describe("traction-aware");
    s.pursuer.guidance = GuidanceGame::Matched;
    // The fast climb: the curve's entry on a 40 rad/s yaw-rate law with the yaw moment first at
    // the torque bound and the model's peak slip angle fed forward; the seeking takes over at
    // 98 % of the model's peak, or at its peak slip angle if the surface gives less, and
    // corrects the model from there (0.9 climbed to 95 % in 0.37 s on μ = 0.3; 0.98 in 0.24 s, the
    // bound's own climb; 0.99 reversed a turn inside a curve on μ = 0.7).
    s.pursuer.near_optimal.entry_pole = Some(40.0);
    s.pursuer.near_optimal.handover = 0.98;
    // Straights after a hard turn: the heading law's triple pole at 8 rad/s instead of 5 unwinds
    // the turn's yaw rate with less overshoot past the line of sight (on μ = 0.5 an overshoot
    // of 0.28 rad made the guidance call for a reversed curve).
    s.pursuer.gains.heading_pole = 8.0;
    // Braking into a curve where the yaw moment left over pays for the faster turn (μ ≤ 0.5 on
    // this robot). From the paper's start, study integrator: κ = 0.9 / 0.85 / 0.8 captured at
    // 5.32 / 5.16 / 5.01 s on μ = 0.3 and 2.99 / 2.97 / 3.13 s on μ = 0.5 (κ = 1: 5.75 and
    // 3.13 s; at 0.8 the build-up no longer pays there); 0.85 is μ = 0.5's best.
    s.pursuer.near_optimal.curve_speed = Some(0.85);
    s
}
