//! A run: the passage loop of a pantograph (or a moving force) over the catenary.
//!
//! Unknowns are displacements from the static state, so gravity and every preload cancel. A
//! dropper whose tension would turn negative goes slack: its stiffness leaves the matrix and
//! its static tension is given back as a constant force; the factor is refreshed then, and
//! only then. Each step repeats the solve until the active sets (contact, slack droppers)
//! settle. `FeSim` holds the state and takes one step; [`simulate_fe`] runs it and records
//! through an `FeSink`.

use alloc::boxed::Box;
use alloc::vec::Vec;
use core::sync::atomic::{AtomicBool, Ordering};

use nalgebra::DVector;

use super::CatenarySpec;
use super::assembly::{Bands, DropperEntries, System, Tap, read};
use super::band::{SymBand, band_product};
use super::contact::{Contact, ContactPoint, Solved};
use super::factor::Factor;
use super::newmark::{Motion, Newmark};
use super::pantograph::{Firmware, FirmwareRecord, MovingChain, Pantograph};
use super::statics::{StaticState, static_state};
use super::twisted::BandFactor;
use crate::error::{CoreError, Rule, non_negative, positive};

/// Steps between looks at the stop flag.
const STOP_CHECK_STEPS: usize = 256;
/// Most active-set passes (droppers, contact) within one step.
const MAX_PASSES: usize = 12;
/// Most steps a run may take.
pub const MAX_FE_STEPS: f64 = 5.0e7;

crate::schema! {
    /// How a passage goes: speed, step, contact and stretch, SI units.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct FeRun {
        /// train speed [m/s].
        speed: f64 = 250.0 / 3.6 => required,
        /// time step [s].
        dt: f64 = 2e-4 => required,
        /// penalty stiffness of the contact [N/m].
        contact_stiffness: f64 = 50_000.0 => required,
        /// pantograph position at t = 0 [m].
        start: f64 = 0.0 => required,
        /// distance run [m].
        distance: f64 = 100.0 => required,
        /// record every this many steps.
        record_every: usize = 1 => required,
        /// record the catenary's energy and the work done on it (one more pass over the
        /// matrices a record).
        energy: bool = false,
    }
}

impl FeRun {
    /// Checks the run against the catenary it runs on; the steps it takes. Errors name the
    /// run's fields, located in `run`.
    fn validate(&self, spec: &CatenarySpec) -> Result<usize, CoreError> {
        self.check(spec).map_err(|e| e.within("run"))
    }

    fn check(&self, spec: &CatenarySpec) -> Result<usize, CoreError> {
        positive("speed", self.speed)?;
        positive("dt", self.dt)?;
        positive("contact_stiffness", self.contact_stiffness)?;
        non_negative("start", self.start)?;
        positive("distance", self.distance)?;
        if self.start + self.distance > spec.length() {
            return Err(CoreError::new(
                "distance",
                self.distance,
                Rule::AtMost {
                    limit: spec.length() - self.start,
                },
            ));
        }
        if self.record_every < 1 {
            return Err(CoreError::new(
                "record_every",
                0.0,
                Rule::AtLeast { limit: 1.0 },
            ));
        }
        let steps = self.distance / (self.speed * self.dt);
        if steps > MAX_FE_STEPS {
            return Err(CoreError::new(
                "dt",
                self.dt,
                Rule::AtLeast {
                    limit: self.distance / (self.speed * MAX_FE_STEPS),
                },
            ));
        }
        Ok(libm::round(steps).max(1.0) as usize)
    }
}

/// A run's record.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FeResult {
    /// Time [s].
    pub time: Vec<f64>,
    /// Pantograph position [m].
    pub position: Vec<f64>,
    /// Contact force [N] (0: no contact; for a moving force, that force).
    pub contact_force: Vec<f64>,
    /// Head height [m] (NaN for a moving force).
    pub head: Vec<f64>,
    /// Contact-wire height at the contact point [m].
    pub wire_at_contact: Vec<f64>,
    /// Contact-wire displacement from rest at each support [m], supports per record.
    pub support_uplift: Vec<f64>,
    /// An active pantograph's command u [N] held over the step to each record (NaN for the
    /// others).
    pub command: Vec<f64>,
    /// What its faulty actuator delivered over that step, rho u + f [N] (NaN for the others).
    pub delivered: Vec<f64>,
    /// An active pantograph's xbar = [chi, x1', x2', x1, x2] at each record, 5 a record, in
    /// the catenary's frame [N s, m/s, m/s, m, m] (empty for the others).
    pub states: Vec<f64>,
    /// Its fault over the step to each record: rho and the bias f [N] (empty for the others).
    pub rho: Vec<f64>,
    pub bias: Vec<f64>,
    /// The aerodynamic forces held over that step, [omega_1 (frame), omega_2 (head)] [N], 2 a
    /// record (empty for the others).
    pub omega: Vec<f64>,
    /// An actuator limit bound over that step (empty for the others).
    pub actuator_limited: Vec<bool>,
    /// Its controller's own states, CONTROLLER_STATES a record (empty for the others).
    pub controller_states: Vec<f64>,
    /// Droppers slack at each record.
    pub slack_droppers: Vec<u32>,
    /// Kinetic plus strain energy of the catenary's motion [J] (exact while every dropper is
    /// taut); empty unless the run asked for it.
    pub energy: Vec<f64>,
    /// Work done on the catenary by the pantograph (or the force) so far [J]; empty unless
    /// the run asked for it.
    pub work: Vec<f64>,
    /// Factorisations after the first.
    pub refactorisations: usize,
    /// Steps taken.
    pub steps: usize,
    /// Time of the first step whose state was not finite [s].
    pub diverged_at: Option<f64>,
}

/// What the passage loop does with each record.
pub(crate) trait FeSink {
    fn take(&mut self, s: &FeSample<'_>);
}

/// One recorded instant.
pub(crate) struct FeSample<'a> {
    /// [s].
    pub(crate) t: f64,
    /// Pantograph position [m].
    pub(crate) position: f64,
    /// Contact force [N].
    pub(crate) force: f64,
    /// Head height [m] (NaN for a moving force).
    pub(crate) head: f64,
    /// Contact-wire height at the contact point [m].
    pub(crate) wire: f64,
    /// An active pantograph's command and delivered force [N] (NaN for the others).
    pub(crate) command: f64,
    pub(crate) delivered: f64,
    /// An active pantograph's firmware (None for the others).
    pub(crate) firmware: Option<FirmwareSample>,
    /// Reduced index of the contact wire's height at each support (None: an anchor).
    supports: &'a [Option<usize>],
    /// The catenary's displacements.
    u: &'a DVector<f64>,
    /// Droppers slack.
    pub(crate) slack: u32,
    /// The catenary's energy and the work done on it [J], when the run asked for them.
    pub(crate) energy: Option<Energy>,
}

/// What an active pantograph's firmware holds, sees and meets at a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FirmwareSample {
    pub(crate) record: FirmwareRecord,
    pub(crate) rho: f64,
    pub(crate) bias: f64,
    pub(crate) aero: crate::AeroForces,
    pub(crate) limited: bool,
}

/// The catenary's energy and the work done on it so far [J].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Energy {
    pub(crate) energy: f64,
    pub(crate) work: f64,
}

impl FeSample<'_> {
    /// Contact-wire displacement from rest at each support [m].
    pub(crate) fn support_uplift(&self) -> impl Iterator<Item = f64> + '_ {
        self.supports.iter().map(|s| s.map_or(0.0, |r| self.u[r]))
    }
}

impl FeSink for FeResult {
    fn take(&mut self, s: &FeSample<'_>) {
        self.time.push(s.t);
        self.position.push(s.position);
        self.contact_force.push(s.force);
        self.head.push(s.head);
        self.wire_at_contact.push(s.wire);
        self.command.push(s.command);
        self.delivered.push(s.delivered);
        if let Some(f) = &s.firmware {
            self.states.extend_from_slice(&f.record.xbar);
            self.rho.push(f.rho);
            self.bias.push(f.bias);
            self.omega.extend_from_slice(&[f.aero.frame, f.aero.head]);
            self.actuator_limited.push(f.limited);
            self.controller_states
                .extend_from_slice(&f.record.controller);
        }
        self.support_uplift.extend(s.support_uplift());
        self.slack_droppers.push(s.slack);
        if let Some(e) = s.energy {
            self.energy.push(e.energy);
            self.work.push(e.work);
        }
    }
}

/// What runs on the wire in a run.
enum Rider<'a> {
    /// A constant upward force [N].
    Force(f64),
    /// A chain of masses (boxed: large beside a force).
    Chain(Box<ChainRider<'a>>),
}

/// A chain of masses, and the firmware of an active pantograph.
struct ChainRider<'a> {
    chain: MovingChain,
    firmware: Option<Firmware<'a>>,
}

/// A = K + a1 C + a0 M with C = alpha M + beta K on the band, less the slack droppers'
/// stiffness and damping, and its factor.
struct Effective {
    /// With every dropper taut.
    taut: SymBand,
    /// With the slack droppers out.
    matrix: SymBand,
    /// Which droppers `matrix` and `factor` leave out.
    factored_slack: Vec<bool>,
    factor: BandFactor,
    /// The stiffness's and the mass's shares, 1 + a1 beta and a0 + a1 alpha.
    ck: f64,
    cm: f64,
    /// Factorisations after the first: cached solves know their factor by it.
    generation: usize,
}

/// A matrix that lost positive definiteness (a NaN, or a slack set that frees a wire).
fn not_positive_definite() -> CoreError {
    CoreError::new("catenary", f64::NAN, Rule::PositiveDefinite)
}

impl Effective {
    fn new(
        bands: &Bands,
        nm: &Newmark,
        droppers: usize,
        rayleigh: (f64, f64),
    ) -> Result<Self, CoreError> {
        let (alpha, beta) = rayleigh;
        let (ck, cm) = (1.0 + nm.a1 * beta, nm.a0 + nm.a1 * alpha);
        let taut = SymBand::combined(ck, &bands.stiffness, cm, &bands.mass);
        let factor = BandFactor::new(&taut).ok_or_else(not_positive_definite)?;
        Ok(Effective {
            matrix: taut.clone(),
            taut,
            factored_slack: alloc::vec![false; droppers],
            factor,
            ck,
            cm,
            generation: 0,
        })
    }

    /// Refactors without the slack droppers' stiffness and beta K damping: the entries of the
    /// droppers that changed are set again from the taut matrix, and the factor is redone
    /// from the first row they touch (the rows above it keep their factor).
    fn refresh(&mut self, droppers: &[DropperEntries], slack: &[bool]) -> Result<(), CoreError> {
        let (mut first, mut last) = (usize::MAX, 0);
        for ((e, &now), was) in droppers.iter().zip(slack).zip(&mut self.factored_slack) {
            if now == *was {
                continue;
            }
            *was = now;
            let k = if now { self.ck * e.stiffness } else { 0.0 };
            let (taut, matrix) = (&self.taut, &mut self.matrix);
            if let Some(c) = e.contact {
                matrix.set(c, c, taut.get(c, c) - k);
                (first, last) = (first.min(c), last.max(c + 1));
            }
            if let Some(m) = e.messenger {
                matrix.set(m, m, taut.get(m, m) - k);
                (first, last) = (first.min(m), last.max(m + 1));
            }
            if let (Some(c), Some(m)) = (e.contact, e.messenger) {
                matrix.set(c, m, taut.get(c, m) + k);
            }
        }
        if first == usize::MAX {
            return Ok(());
        }
        if !self.factor.refactor(&self.matrix, first, last) {
            return Err(not_positive_definite());
        }
        self.generation += 1;
        Ok(())
    }
}

/// The work done on the catenary by the load on the wire, by the trapezoid over each step:
/// Newmark's average acceleration balances exactly this against the energy.
struct Work {
    /// So far [J].
    total: f64,
    /// The last step's taps and the force on them [N].
    taps: Vec<Tap>,
    force: f64,
}

/// Whether a step's state is finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stepped {
    Finite,
    Diverged,
}

/// How a passage ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ended {
    Finished,
    Diverged { at: f64 },
    Stopped,
}

/// A run in progress: the catenary's state and what runs on it, advanced by [`FeSim::step`].
pub(crate) struct FeSim<'a> {
    run: &'a FeRun,
    st: StaticState,
    sys: System,
    bands: Bands,
    nm: Newmark,
    /// Rayleigh's alpha [1/s] and beta [s].
    alpha: f64,
    beta: f64,
    effective: Effective,
    slack: Vec<bool>,
    catenary: Motion,
    rider: Rider<'a>,
    contact: Contact,
    /// The element holding the contact point (where the next search starts) and its taps.
    element: usize,
    taps: Vec<Tap>,
    supports: Vec<Option<usize>>,
    /// The contact force [N] and the wire's height under it [m] at the last step's end.
    force: f64,
    wire: f64,
    work: Work,
    /// Steps taken, and the steps of the run.
    k: usize,
    steps: usize,
    /// The history terms of the next step in increment form (`Newmark::history_increment`,
    /// taken as the step before ends): the new displacements are `base` + A^-1 (K q + loads);
    /// `history` = K q; and the right-hand side (scratch, kept to spare allocations a step).
    base: Vec<f64>,
    q: Vec<f64>,
    history: Vec<f64>,
    rhs: Vec<f64>,
    /// Whether `rhs` is the right-hand side (else `history` is).
    rhs_differs: bool,
    /// The storage of the displacements before the last step, for the next solve.
    spare: Option<DVector<f64>>,
}

impl<'a> FeSim<'a> {
    /// Checks the inputs and sets the run at t = 0: the catenary at rest under the
    /// pantograph's static force, the pantograph at rest on it (an active one pressing with
    /// its reference force, which its actuator then has to deliver).
    pub(crate) fn new(
        spec: &CatenarySpec,
        pantograph: &'a Pantograph,
        run: &'a FeRun,
    ) -> Result<Self, CoreError> {
        pantograph.validate()?;
        spec.validate()?;
        let steps = run.validate(spec)?;
        let active = pantograph.active();
        if let Some(ac) = active.and_then(|a| a.actuator.as_ref()) {
            ac.validate(run.dt)?;
        }
        if let Some(s) = active.and_then(|a| a.sampling.as_ref()) {
            s.validate(run.dt).map_err(|e| e.within("sampling"))?;
        }
        let st = static_state(spec)?;
        let sys = System::new(spec, &st.mesh, &st.dropper_length, &st.dropper_stiffness);
        let nm = Newmark::new(run.dt);
        let (alpha, beta) = spec.damping.coefficients();
        let bands = Bands::of(&sys)?;
        let effective = Effective::new(&bands, &nm, sys.droppers.len(), (alpha, beta))?;
        let x0 = x_at(run, 0);
        let force = pantograph.static_force();
        let (rhs, taps) = sys.point_load(&st.mesh, x0, force);
        let element = sys.taps(&st.mesh, x0, 0).1;
        let u = Factor::new(&sys.stiffness)
            .ok_or_else(not_positive_definite)?
            .solve(&rhs);
        let wire = st.contact_height(x0, 0).0 + read(&taps, &u);
        let rider = match pantograph.chain() {
            None => Rider::Force(force),
            Some(c) => Rider::Chain(Box::new(ChainRider {
                chain: MovingChain::at_rest(
                    &c,
                    wire,
                    run.contact_stiffness,
                    &nm,
                    force,
                    active.is_some(),
                )?,
                firmware: active.map(|a| Firmware::new(a, run.dt)),
            })),
        };
        let n = sys.order();
        let mut sim = FeSim {
            run,
            slack: alloc::vec![false; sys.droppers.len()],
            supports: sys.support_rows(&st.mesh),
            st,
            sys,
            bands,
            nm,
            alpha,
            beta,
            effective,
            catenary: Motion::resting(u),
            rider,
            contact: Contact::new(),
            element,
            work: Work {
                total: 0.0,
                taps: taps.clone(),
                force,
            },
            taps,
            force,
            wire,
            k: 0,
            steps,
            base: alloc::vec![0.0; n],
            q: alloc::vec![0.0; n],
            history: alloc::vec![0.0; n],
            rhs: alloc::vec![0.0; n],
            rhs_differs: false,
            spare: None,
        };
        let shares = (sim.effective.ck, sim.effective.cm);
        let rayleigh = (sim.alpha, sim.beta);
        let (base, q) = (&mut sim.base, &mut sim.q);
        sim.nm
            .history_increment(&sim.catenary, rayleigh, shares, base, q);
        Ok(sim)
    }

    /// One step of dt.
    pub(crate) fn step(&mut self) -> Result<Stepped, CoreError> {
        self.k += 1;
        let x = x_at(self.run, self.k);
        (self.taps, self.element) = self.sys.taps(&self.st.mesh, x, self.element);
        let rest_height = self.st.contact_height(x, self.element).0;
        band_product(&self.bands.stiffness, &self.q, &mut self.history);
        let chain_rhs = self.chain_rhs();
        let solved = self.solve(rest_height, chain_rhs)?;
        let on_wire = match self.rider {
            Rider::Chain(_) if !self.contact.touching => 0.0,
            _ => solved.force,
        };
        self.add_work(&solved.catenary, on_wire);
        let shares = (self.effective.ck, self.effective.cm);
        let (finite, before) = self.nm.advance_with_history(
            &mut self.catenary,
            solved.catenary,
            (self.alpha, self.beta),
            shares,
            &mut self.base,
            &mut self.q,
        );
        self.spare = Some(before);
        self.advance_chain(solved.chain);
        self.force = on_wire;
        self.wire = rest_height + read(&self.taps, &self.catenary.u);
        Ok(if finite {
            Stepped::Finite
        } else {
            Stepped::Diverged
        })
    }

    /// The chain's right-hand side under its firmware's forces (None for a moving force).
    fn chain_rhs(&mut self) -> Option<DVector<f64>> {
        match &mut self.rider {
            Rider::Force(_) => None,
            Rider::Chain(c) => {
                let ChainRider { chain, firmware } = &mut **c;
                let drive = match firmware {
                    Some(fw) => fw.drive(self.k, self.run.dt, &chain.motion),
                    None => DVector::zeros(chain.len()),
                };
                Some(chain.rhs(&self.nm, &drive))
            }
        }
    }

    /// The step's end: solved again while the contact or a dropper changes state (at most
    /// [`MAX_PASSES`] times).
    fn solve(
        &mut self,
        rest_height: f64,
        chain_rhs: Option<DVector<f64>>,
    ) -> Result<Solved, CoreError> {
        let yp = match (&self.rider, &chain_rhs) {
            (Rider::Chain(c), Some(rhs)) => &c.chain.inverse * rhs,
            _ => DVector::zeros(0),
        };
        let mut passes = 0;
        loop {
            passes += 1;
            self.slack_rhs();
            let s = self.solve_once(&yp, rest_height);
            let mut changed = false;
            if let Rider::Chain(_) = self.rider {
                let at = ContactPoint {
                    taps: &self.taps,
                    rest_height,
                };
                changed = self.contact.update(&s, &at);
            }
            if self.update_slack(&s.catenary) {
                self.effective.refresh(&self.sys.droppers, &self.slack)?;
                changed = true;
            }
            if !changed || passes >= MAX_PASSES {
                return Ok(Solved {
                    force: s.force.max(0.0),
                    ..s
                });
            }
        }
    }

    /// `rhs`: the history term with the slack droppers' static tensions given back; their
    /// share of the stiffness-proportional damping beta K leaves it (as their stiffness and
    /// damping leave the matrix). Copied only when it differs from `history`: a dropper is
    /// slack, or a force rides the wire.
    fn slack_rhs(&mut self) {
        self.rhs_differs = matches!(self.rider, Rider::Force(_)) || self.slack.contains(&true);
        if !self.rhs_differs {
            return;
        }
        let rhs = &mut self.rhs;
        rhs.copy_from_slice(&self.history);
        for (d, e) in self.sys.droppers.iter().enumerate() {
            if self.slack[d] {
                let t0 = self.st.dropper_tension[d];
                let stretch_rate = e.stretch(&self.q);
                if let Some(c) = e.contact {
                    rhs[c] -= t0 - e.stiffness * stretch_rate;
                }
                if let Some(m) = e.messenger {
                    rhs[m] += t0 - e.stiffness * stretch_rate;
                }
            }
        }
    }

    /// One solve of `rhs` for the current active sets; `yp` is the chain's solve alone.
    fn solve_once(&mut self, yp: &DVector<f64>, rest_height: f64) -> Solved {
        let n = self.sys.order();
        let mut y = self.spare.take().unwrap_or_else(|| DVector::zeros(n));
        let factor = &self.effective.factor;
        match &self.rider {
            Rider::Force(f) => {
                for t in &self.taps {
                    self.rhs[t.row] += f * t.shape;
                }
                factor.solve_plus(&self.rhs, &self.base, y.as_mut_slice());
                Solved {
                    catenary: y,
                    chain: DVector::zeros(0),
                    force: *f,
                }
            }
            Rider::Chain(c) => {
                let at = ContactPoint {
                    taps: &self.taps,
                    rest_height,
                };
                let rhs = if self.rhs_differs {
                    &self.rhs
                } else {
                    &self.history
                };
                factor.solve_plus(rhs, &self.base, y.as_mut_slice());
                self.contact.solve(
                    factor,
                    self.effective.generation,
                    &at,
                    y,
                    yp.clone(),
                    &c.chain.inverse,
                    self.run.contact_stiffness,
                )
            }
        }
    }

    /// Each dropper's state for the displacements `u`: slack where its tension would turn
    /// negative. True if one changed.
    fn update_slack(&mut self, u: &DVector<f64>) -> bool {
        let mut changed = false;
        for (d, e) in self.sys.droppers.iter().enumerate() {
            let tension =
                self.st.dropper_tension[d] + self.st.dropper_stiffness[d] * e.stretch(u.as_slice());
            let is_slack = tension < 0.0;
            if is_slack != self.slack[d] {
                self.slack[d] = is_slack;
                changed = true;
            }
        }
        changed
    }

    /// The work of the step's load on the wire, `on_wire` [N] at its end, moving it to `u_new`.
    fn add_work(&mut self, u_new: &DVector<f64>, on_wire: f64) {
        let u = &self.catenary.u;
        let du_at = |r: usize| u_new[r] - u[r];
        let w = &mut self.work;
        w.total += 0.5
            * (w.taps
                .iter()
                .map(|t| w.force * t.shape * du_at(t.row))
                .sum::<f64>()
                + self
                    .taps
                    .iter()
                    .map(|t| on_wire * t.shape * du_at(t.row))
                    .sum::<f64>());
        w.taps.clone_from(&self.taps);
        w.force = on_wire;
    }

    /// Moves the chain to `z_new`, and its firmware's chi over the step.
    fn advance_chain(&mut self, z_new: DVector<f64>) {
        if let Rider::Chain(c) = &mut self.rider {
            let ChainRider { chain, firmware } = &mut **c;
            let before = firmware
                .as_ref()
                .map_or(0.0, |f| f.suspension(&chain.motion));
            let _ = self.nm.advance(&mut chain.motion, z_new);
            if let Some(fw) = firmware {
                fw.integrate_chi(before, &chain.motion, self.run.dt);
            }
        }
    }

    /// The state now, as recorded.
    pub(crate) fn sample(&self) -> FeSample<'_> {
        let (head, command, delivered) = match &self.rider {
            Rider::Force(_) => (f64::NAN, f64::NAN, f64::NAN),
            Rider::Chain(c) => (
                c.chain.head(),
                c.firmware.as_ref().map_or(f64::NAN, |f| f.command),
                c.firmware.as_ref().map_or(f64::NAN, |f| f.delivered),
            ),
        };
        let firmware = match &self.rider {
            Rider::Chain(c) => c.firmware.as_ref().map(|f| FirmwareSample {
                record: f.record(&c.chain.motion),
                rho: f.rho,
                bias: f.bias,
                aero: f.aero,
                limited: f.limited,
            }),
            Rider::Force(_) => None,
        };
        FeSample {
            t: self.k as f64 * self.run.dt,
            position: x_at(self.run, self.k),
            force: self.force,
            head,
            wire: self.wire,
            command,
            delivered,
            firmware,
            supports: &self.supports,
            u: &self.catenary.u,
            slack: self.slack.iter().filter(|s| **s).count() as u32,
            energy: self.run.energy.then(|| Energy {
                energy: self.sys.energy(&self.catenary.u, &self.catenary.v),
                work: self.work.total,
            }),
        }
    }

    /// Records the start, then steps to the run's end, recording every `record_every` steps;
    /// looks at `stop` every [`STOP_CHECK_STEPS`] steps.
    fn passage<S: FeSink>(&mut self, sink: &mut S, stop: &AtomicBool) -> Result<Ended, CoreError> {
        sink.take(&self.sample());
        for k in 1..=self.steps {
            if k % STOP_CHECK_STEPS == 0 && stop.load(Ordering::Relaxed) {
                return Ok(Ended::Stopped);
            }
            if self.step()? == Stepped::Diverged {
                return Ok(Ended::Diverged {
                    at: k as f64 * self.run.dt,
                });
            }
            if k % self.run.record_every == 0 {
                sink.take(&self.sample());
            }
        }
        Ok(Ended::Finished)
    }
}

/// Pantograph position at step k [m].
fn x_at(run: &FeRun, step: usize) -> f64 {
    run.start + run.speed * run.dt * step as f64
}

/// Runs `pantograph` over `spec` as `run` says. None when `stop` was raised.
pub fn simulate_fe(
    spec: &CatenarySpec,
    pantograph: &Pantograph,
    run: &FeRun,
    stop: &AtomicBool,
) -> Result<Option<FeResult>, CoreError> {
    let mut sim = FeSim::new(spec, pantograph, run)?;
    let mut out = FeResult {
        steps: sim.steps,
        ..FeResult::default()
    };
    out.time.reserve(sim.steps / run.record_every + 1);
    match sim.passage(&mut out, stop)? {
        Ended::Stopped => return Ok(None),
        Ended::Diverged { at } => out.diverged_at = Some(at),
        Ended::Finished => {}
    }
    out.refactorisations = sim.effective.generation;
    Ok(Some(out))
}
