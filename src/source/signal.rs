//! The `Signal` trait: a scalar function of time with its analytic derivative.
//!
//! The exact solutions in [`crate::reference`] need both the excitation s(t) and its
//! derivative s'(t); they take anything implementing [`Signal`]: a [`TimeProfile`]
//! (from a scene) or a pair of closures ([`FnSignal`]).
//!
//! [`TimeProfile`]: super::TimeProfile

/// A causal scalar signal s(t) (t in seconds) with its analytic derivative.
pub trait Signal {
    /// s(t).
    fn value(&self, t: f64) -> f64;

    /// s'(t) = ds/dt. Where s has a kink this is the right-hand derivative.
    fn derivative(&self, t: f64) -> f64;

    /// Time (s) after which s and s' are identically zero or below 1e-12 of their
    /// peak scale; `f64::INFINITY` when the signal never ends.
    fn active_until(&self) -> f64 {
        f64::INFINITY
    }

    /// Times (s) where the quadratures of [`crate::reference`] split their intervals:
    /// where s or s' is discontinuous (switch-on, kinks, table samples) and where a
    /// pulse starts, peaks and ends, so that a narrow pulse after a long quiet span is
    /// never stepped over by the first quadrature nodes.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }
}

impl<S: Signal + ?Sized> Signal for &S {
    fn value(&self, t: f64) -> f64 {
        (**self).value(t)
    }
    fn derivative(&self, t: f64) -> f64 {
        (**self).derivative(t)
    }
    fn active_until(&self) -> f64 {
        (**self).active_until()
    }
    fn breakpoints(&self) -> Vec<f64> {
        (**self).breakpoints()
    }
}

/// A [`Signal`] made of two closures, s(t) and s'(t).
///
/// By default it is taken to be active for all times and to have no breakpoints;
/// give them with [`with_active_until`](Self::with_active_until) and
/// [`with_breakpoints`](Self::with_breakpoints) when s' is confined to a short span
/// (the quadratures of [`crate::reference`] would otherwise have to find it). The
/// caller is responsible for s' being the derivative of s, and for s = 0 for t < 0
/// where a reference assumes causality.
#[derive(Clone)]
pub struct FnSignal<V, D> {
    value: V,
    derivative: D,
    active_until: f64,
    breakpoints: Vec<f64>,
}

impl<V, D> FnSignal<V, D>
where
    V: Fn(f64) -> f64,
    D: Fn(f64) -> f64,
{
    /// s(t) = `value(t)`, s'(t) = `derivative(t)`.
    pub fn new(value: V, derivative: D) -> Self {
        FnSignal {
            value,
            derivative,
            active_until: f64::INFINITY,
            breakpoints: Vec::new(),
        }
    }

    /// Declares s and s' negligible after `t` (s).
    pub fn with_active_until(mut self, t: f64) -> Self {
        self.active_until = t;
        self
    }

    /// Declares the times (s) where quadratures should split.
    pub fn with_breakpoints(mut self, times: Vec<f64>) -> Self {
        self.breakpoints = times;
        self
    }
}

impl<V, D> Signal for FnSignal<V, D>
where
    V: Fn(f64) -> f64,
    D: Fn(f64) -> f64,
{
    fn value(&self, t: f64) -> f64 {
        (self.value)(t)
    }
    fn derivative(&self, t: f64) -> f64 {
        (self.derivative)(t)
    }
    fn active_until(&self) -> f64 {
        self.active_until
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.breakpoints.clone()
    }
}

impl<V, D> std::fmt::Debug for FnSignal<V, D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnSignal")
            .field("active_until", &self.active_until)
            .field("breakpoints", &self.breakpoints)
            .finish_non_exhaustive()
    }
}
