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

    /// Times (s) where s or s' is discontinuous (switch-on, kinks, table samples).
    /// Quadratures in [`crate::reference`] split their intervals there.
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

/// A [`Signal`] made of two closures, s(t) and s'(t). It is taken to be active for
/// all times and smooth (no breakpoints); the caller is responsible for s'(t) being
/// the derivative of s(t) and for s(t) = 0 for t < 0 where a reference assumes
/// causality.
#[derive(Clone, Copy)]
pub struct FnSignal<V, D> {
    /// s(t).
    pub value: V,
    /// s'(t).
    pub derivative: D,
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
}

impl<V, D> std::fmt::Debug for FnSignal<V, D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FnSignal")
    }
}
