//! The solved games of a study, each distinct game once, keyed by what defines it.

use crate::game::GameParams;
use crate::game::solver::{SolverSettings, ValueFunction};
use crate::game::traction::{TractionValue, Variant as TractionVariant};
use crate::scenario::{PursuerKind, Scenario, ScenarioError};
use crate::tire::{MagicFormula, ShapeTable};
use std::collections::HashMap;
use std::sync::Arc;

/// The identity of a classical game: its parameters and solver settings, to the bit. Runs with
/// the same key share one solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GameKey([u64; 9]);

impl GameKey {
    /// The key of a game solved with `settings`.
    pub fn of(g: &GameParams, settings: &SolverSettings) -> Self {
        let (s, b) = (settings, f64::to_bits);
        Self([
            b(g.pursuer_speed),
            b(g.evader_speed),
            b(g.capture_radius),
            b(g.turn_radius),
            b(s.extent),
            s.nodes as u64,
            b(s.t_max),
            b(s.snapshot_interval),
            b(s.sl_courant),
        ])
    }

    /// The key of a scenario's classical game (its guidance's).
    pub fn of_scenario(s: &Scenario) -> Self {
        Self::of(&s.game_params(), &s.solver)
    }
}

/// The identity of a traction-optimal run's game: its limits and its grid
/// (`traction_game`), to the bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TractionKey([u64; 18]);

impl TractionKey {
    /// The key of a scenario's game under the traction limit; `None` for another pursuer.
    pub fn of_scenario(s: &Scenario) -> Option<Self> {
        (s.pursuer.kind == PursuerKind::TractionOptimal).then(|| {
            let l = s.traction_limits(TractionVariant::InstantTurn);
            let g = &s.traction_game;
            Self(
                [
                    l.top_speed,
                    l.min_speed,
                    l.evader_speed,
                    l.capture_radius,
                    l.traction_accel,
                    l.wheel_force,
                    l.max_yaw_rate,
                    l.mass,
                    l.yaw_inertia,
                    l.half_track,
                    l.axle_offset,
                    g.extent,
                    g.nodes as f64,
                    g.speed_nodes as f64,
                    g.yaw_nodes as f64,
                    g.turn_samples as f64,
                    g.sl_courant,
                    g.t_max,
                ]
                .map(f64::to_bits),
            )
        })
    }
}

/// The games a run needs: its guidance's, and its optimal evader's when that is another.
fn needed(s: &Scenario) -> Vec<GameParams> {
    let mut out = Vec::new();
    if s.needs_game() {
        out.push(s.game_params());
    }
    if s.evader_needs_own_game() {
        out.push(s.evader_game_params());
    }
    out
}

/// The solved games of a set of runs, each distinct game once: the classical games (guidance
/// and evasion) and the games under the traction limit of traction-optimal runs.
#[derive(Debug, Clone, Default)]
pub struct Games(
    HashMap<GameKey, Arc<ValueFunction>>,
    HashMap<TractionKey, Arc<TractionValue>>,
    HashMap<[u64; 4], Arc<ShapeTable>>,
);

/// The key of a lateral curve: its coefficients, to the bit.
fn curve_key(c: &MagicFormula) -> [u64; 4] {
    [c.b, c.c, c.e, c.sv].map(f64::to_bits)
}

/// What carries a scenario to run: a study's job ([`super::Job`]) or a scenario itself.
pub trait HasScenario {
    /// The scenario.
    fn scenario(&self) -> &Scenario;
}

impl HasScenario for Scenario {
    fn scenario(&self) -> &Scenario {
        self
    }
}

impl Games {
    /// The distinct games the runs need that are not here yet.
    pub fn missing<'a, J: HasScenario + 'a>(
        &self,
        jobs: impl IntoIterator<Item = &'a J>,
    ) -> Vec<(GameParams, SolverSettings)> {
        let mut seen = std::collections::BTreeMap::new();
        for j in jobs {
            for g in needed(j.scenario()) {
                let k = GameKey::of(&g, &j.scenario().solver);
                if !self.0.contains_key(&k) {
                    seen.entry(k).or_insert((g, j.scenario().solver));
                }
            }
        }
        seen.into_values().collect()
    }

    /// Solves the missing games (in parallel on the current rayon pool); returns how many.
    pub fn solve_missing<'a, J: HasScenario + 'a>(
        &mut self,
        jobs: impl IntoIterator<Item = &'a J>,
    ) -> Result<usize, ScenarioError> {
        use rayon::prelude::*;
        let jobs: Vec<&J> = jobs.into_iter().collect();
        let todo = self.missing(jobs.iter().copied());
        let solved: Vec<(GameKey, Arc<ValueFunction>)> = todo
            .par_iter()
            .map(|(g, s)| Ok((GameKey::of(g, s), Arc::new(ValueFunction::solve(g, s)?))))
            .collect::<Result<_, ScenarioError>>()?;
        let mut traction: std::collections::BTreeMap<TractionKey, &Scenario> = std::collections::BTreeMap::new();
        for j in jobs.iter() {
            if let Some(k) = TractionKey::of_scenario(j.scenario())
                && !self.1.contains_key(&k)
            {
                traction.entry(k).or_insert(j.scenario());
            }
        }
        let traction: Vec<(TractionKey, Arc<TractionValue>)> = traction
            .into_par_iter()
            .map(|(k, s)| Ok((k, crate::plan::solve_traction_game(s)?)))
            .collect::<Result<_, ScenarioError>>()?;
        let n = solved.len() + traction.len();
        self.0.extend(solved);
        self.1.extend(traction);
        // The plants' lateral-curve tables, one per curve, for every run to share.
        for j in &jobs {
            let curve = j.scenario().surface.lateral;
            self.2.entry(curve_key(&curve)).or_insert_with(|| Arc::new(ShapeTable::new(&curve)));
        }
        Ok(n)
    }

    /// The table of a run's plant's lateral curve, if here ([`Games::solve_missing`] builds it).
    pub fn lateral_table(&self, s: &Scenario) -> Option<Arc<ShapeTable>> {
        self.2.get(&curve_key(&s.surface.lateral)).cloned()
    }

    /// The game under the traction limit of a traction-optimal run, if here.
    pub fn get_traction(&self, s: &Scenario) -> Option<Arc<TractionValue>> {
        TractionKey::of_scenario(s).and_then(|k| self.1.get(&k).cloned())
    }

    /// Adds a solved (or saved) game for every run that needs it; returns how many runs use it.
    pub fn offer<'a, J: HasScenario + 'a>(
        &mut self,
        value: &Arc<ValueFunction>,
        jobs: impl IntoIterator<Item = &'a J>,
    ) -> usize {
        let mut n = 0;
        for j in jobs {
            if needed(j.scenario()).contains(&value.game) && value.settings == j.scenario().solver {
                self.0.entry(GameKey::of(&value.game, &value.settings)).or_insert_with(|| value.clone());
                n += 1;
            }
        }
        n
    }

    /// Adds a saved game under the traction limit for every traction-optimal run it fits
    /// ([`crate::plan::check_traction_game`]); returns how many runs use it.
    pub fn offer_traction<'a, J: HasScenario + 'a>(
        &mut self,
        game: &Arc<TractionValue>,
        jobs: impl IntoIterator<Item = &'a J>,
    ) -> usize {
        let mut n = 0;
        for j in jobs {
            if let Some(k) = TractionKey::of_scenario(j.scenario())
                && crate::plan::check_traction_game(j.scenario(), game).is_ok()
            {
                self.1.entry(k).or_insert_with(|| game.clone());
                n += 1;
            }
        }
        n
    }

    /// The game of a scenario's guidance, if here.
    pub fn get(&self, s: &Scenario) -> Option<Arc<ValueFunction>> {
        self.0.get(&GameKey::of_scenario(s)).cloned()
    }

    /// The game of a scenario's optimal evader when it plays its own, if here.
    pub fn get_evader(&self, s: &Scenario) -> Option<Arc<ValueFunction>> {
        if !s.evader_needs_own_game() {
            return None;
        }
        self.0.get(&GameKey::of(&s.evader_game_params(), &s.solver)).cloned()
    }

    /// Number of distinct games.
    pub fn len(&self) -> usize {
        self.0.len() + self.1.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty() && self.1.is_empty()
    }
}
