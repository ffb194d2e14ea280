//! The supervisor's state machine, one sample at a time: what the residuals say against the
//! thresholds in force ([`Scan`]), then the transition of the state it is in — no episode,
//! a contact, a collision (the module docs of [`super`] give the rules).

use nalgebra::SVector;

use super::{Active, EventKind, Supervisor, SupervisorOutput};
use crate::elapsed::{reached, within};
use crate::episode::{EpisodeKind, Reaction};
use crate::scalar::Scalar;

impl<T: Scalar, const N: usize> Supervisor<T, N> {
    /// The thresholds in force and what this sample's residuals say of them; keeps the onset
    /// trackers.
    pub(super) fn scan(
        &mut self,
        t: T,
        lpob: &SVector<T, N>,
        bpob: &SVector<T, N>,
        impact: &SVector<T, N>,
    ) -> Scan<T, N> {
        let n1 = self.n1;
        let n2 = self.options.impact_thresholds.select(&self.states);
        let (release_fraction, impact_ratio, onset_fraction) = (
            self.options.release_fraction,
            self.options.impact_ratio,
            self.options.onset_fraction,
        );
        let mut s = Scan {
            isolation_n1: self.n1_constant,
            contact_isolation_n1: self.n1_contact,
            above: false,
            below_release: true,
            onset: None,
            impact_hit: false,
        };
        let mut impact_half = false;
        // Nearly every sample has every joint below the release level (release_fraction ≤ 1,
        // so also below N1): then a pass without branches or `Option`s decides it. Otherwise
        // the full pass below, which gives the same flags.
        let mut any_over_release = false;
        for i in 0..N {
            let (l, y) = (lpob[i].abs(), impact[i].abs());
            let release = release_fraction * n1[i];
            any_over_release |= l > release;
            s.below_release &= l < release;
            impact_half |= y > onset_fraction * n2[i];
        }
        if !any_over_release {
            self.lpob_onset = [None; N];
        } else {
            for i in 0..N {
                let (l, y) = (lpob[i].abs(), impact[i].abs());
                s.above |= l > n1[i];
                self.lpob_onset[i] = if l > release_fraction * n1[i] {
                    Some(self.lpob_onset[i].unwrap_or(t))
                } else {
                    None
                };
                // The onset of a contact: of the joints above N1, the most recent start of a
                // run above the release level (a joint that has hovered there for long says
                // nothing of this force).
                if l > n1[i] {
                    let start = self.lpob_onset[i].unwrap_or(t);
                    s.onset = Some(s.onset.map_or(start, |o: T| o.max(start)));
                }
                // A rising force: the BPOB (≈ τ̇/K2 for slow forces) and the impact band push the
                // same way as the LPOB. A push being let go falls, and its curvature jump at the
                // end reaches the impact band with the BPOB of the opposite sign.
                let rising = bpob[i] * lpob[i] > T::zero() && impact[i] * lpob[i] > T::zero();
                s.impact_hit |= rising && y > n2[i] && l > n1[i] && y >= impact_ratio * l;
            }
        }
        self.impact_onset = if impact_half {
            Some(self.impact_onset.unwrap_or(t))
        } else {
            None
        };
        s
    }

    /// No episode open: a collision or a contact may begin.
    pub(super) fn step_normal(
        &mut self,
        t: T,
        r: &Residuals<'_, T, N>,
        s: &Scan<T, N>,
    ) -> SupervisorOutput<T, N> {
        let mut out = SupervisorOutput::NOTHING;
        if s.impact_hit {
            out.event = Some(self.open_collision(t, r.lpob, r.bpob, &s.isolation_n1, None));
        } else if s.above {
            out.event = Some(self.open_contact(
                t,
                s.onset.unwrap_or(t),
                r.lpob,
                r.bpob,
                &s.contact_isolation_n1,
                false,
            ));
        }
        out
    }

    /// A contact is open: it may become a collision, pause, end, or wait to resume.
    pub(super) fn step_contact(
        &mut self,
        mut a: Active<T, N>,
        t: T,
        r: &Residuals<'_, T, N>,
        s: &Scan<T, N>,
    ) -> SupervisorOutput<T, N> {
        let o = self.options;
        let mut out = SupervisorOutput::NOTHING;
        // A sample that opens a new episode is that episode's, not this one's: its peaks and
        // its isolation are tracked only once it is known to belong here.
        if s.impact_hit {
            if within(t - a.episode.t_detect, o.upgrade_window) {
                out.event = Some(self.open_collision(t, r.lpob, r.bpob, &s.isolation_n1, Some(a)));
            } else {
                self.active = Some(a);
                out.closed = self.close(t);
                out.event = Some(self.open_collision(t, r.lpob, r.bpob, &s.isolation_n1, None));
            }
            return out;
        }
        if s.above && a.gone_since.is_some() {
            // A new touch while the task waits to resume: the last contact ended when it went;
            // this one is a new episode, and the task stays paused.
            self.active = Some(a);
            out.closed = self.close(t);
            let onset = s.onset.unwrap_or(t);
            out.event =
                Some(self.open_contact(t, onset, r.lpob, r.bpob, &s.contact_isolation_n1, true));
            return out;
        }
        a.track(r);
        a.isolator.update(r.lpob, &s.contact_isolation_n1);
        let (link, direction) = a.isolator.decide(&o.isolation, EpisodeKind::Contact);
        a.episode.link = link;
        a.episode.direction = direction;
        if s.above {
            a.release_since = None;
        } else if s.below_release {
            let since = a.release_since.unwrap_or(t);
            a.release_since = Some(since);
            if a.gone_since.is_none() && reached(t - since, o.release_time) {
                if a.paused {
                    a.gone_since = Some(since);
                } else {
                    self.active = Some(a);
                    out.event = Some(Self::event(&a, EventKind::ContactEnd, t, Reaction::None));
                    out.closed = self.close(since);
                    return out;
                }
            }
        } else {
            a.release_since = None;
        }
        if let Some(gone) = a.gone_since {
            if reached(t - gone, o.resume_after) {
                a.episode.push_action(Reaction::Resume, t);
                self.active = Some(a);
                out.event = Some(Self::event(
                    &a,
                    EventKind::ContactResume,
                    t,
                    Reaction::Resume,
                ));
                out.closed = self.close(gone);
                return out;
            }
        } else if !a.paused && !self.latched && reached(t - a.episode.t_detect, o.pause_after) {
            a.paused = true;
            a.episode.push_action(Reaction::Pause, t);
            out.event = Some(Self::event(&a, EventKind::ContactPause, t, Reaction::Pause));
        }
        self.active = Some(a);
        out
    }

    /// A collision is open: its link is decided over the isolation window, and it ends once the
    /// residual has decayed (the latch stays).
    pub(super) fn step_collision(
        &mut self,
        mut a: Active<T, N>,
        t: T,
        r: &Residuals<'_, T, N>,
        s: &Scan<T, N>,
    ) -> SupervisorOutput<T, N> {
        let o = self.options;
        let mut out = SupervisorOutput::NOTHING;
        a.track(r);
        if !a.isolator.frozen {
            a.isolator.update(r.lpob, &s.isolation_n1);
            if reached(t - a.episode.t_detect, o.isolation.window) || a.isolator.past_peak(r.lpob) {
                a.isolator.frozen = true;
                let (link, direction) = a.isolator.decide(&o.isolation, EpisodeKind::Collision);
                a.episode.link = link;
                a.episode.direction = direction;
                out.event = Some(Self::event(
                    &a,
                    EventKind::CollisionIsolated,
                    t,
                    Reaction::None,
                ));
            }
        }
        if s.below_release {
            let since = a.release_since.unwrap_or(t);
            a.release_since = Some(since);
            if a.isolator.frozen && reached(t - since, o.release_time) {
                self.active = Some(a);
                if out.event.is_none() {
                    out.event = Some(Self::event(&a, EventKind::CollisionEnd, t, Reaction::None));
                }
                out.closed = self.close(since);
                return out;
            }
        } else {
            a.release_since = None;
        }
        self.active = Some(a);
        out
    }
}

/// One sample's LPOB and BPOB residuals.
pub(super) struct Residuals<'a, T: Scalar, const N: usize> {
    pub(super) lpob: &'a SVector<T, N>,
    pub(super) bpob: &'a SVector<T, N>,
}

/// What one sample's residuals say against the thresholds in force.
pub(super) struct Scan<T: Scalar, const N: usize> {
    /// The constant N1 in force (without the envelope), for a collision's isolation.
    isolation_n1: SVector<T, N>,
    /// N1 in force without the rest torque's spread, for a contact's isolation.
    contact_isolation_n1: SVector<T, N>,
    /// Some joint's LPOB exceeds N1.
    above: bool,
    /// Every joint's LPOB is below the release level.
    below_release: bool,
    /// The onset of a contact, if one is above N1.
    onset: Option<T>,
    /// A rising impact on some joint (the collision test of the module docs).
    impact_hit: bool,
}
