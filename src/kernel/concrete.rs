//! Running a pair loop on the concrete kernel type instead of the trait object.
//!
//! The operator assembly evaluates ∇W once per neighbour pair (10⁷–10⁸ times for a
//! large scene). Through `&dyn SmoothingKernel` every evaluation is an indirect call
//! that the compiler can neither inline nor vectorise; [`with_concrete_kernel`] looks
//! the kernel up once, outside the loop, and hands the loop a concrete type, so the
//! loop is compiled once per built-in kernel.

use super::{
    CubicSpline, Gaussian, KernelKind, QuinticSpline, SmoothingKernel, WendlandC2, WendlandC4,
};

/// A computation generic over the kernel type (a closure cannot be generic).
pub trait KernelTask {
    /// What the computation returns.
    type Output;

    /// Runs the computation with kernel `kernel`.
    fn run<K: SmoothingKernel + ?Sized>(self, kernel: &K) -> Self::Output;
}

/// Runs `task` with the concrete type of `kernel` when it is a built-in kernel
/// ([`SmoothingKernel::kind`]), else with the trait object itself. The concrete kernel
/// is rebuilt from its [`KernelKind`], so it is the same kernel value for value.
pub fn with_concrete_kernel<T: KernelTask>(kernel: &dyn SmoothingKernel, task: T) -> T::Output {
    match kernel.kind() {
        Some(KernelKind::Cubic) => task.run(&CubicSpline),
        Some(KernelKind::Gaussian { sigma }) => task.run(&Gaussian { sigma }),
        Some(KernelKind::WendlandC2) => task.run(&WendlandC2),
        Some(KernelKind::WendlandC4) => task.run(&WendlandC4),
        Some(KernelKind::Quintic) => task.run(&QuinticSpline),
        None => task.run(kernel),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hint::black_box;

    /// Reports the name of the type the task ran with and a gradient value (of
    /// arguments the compiler cannot fold into constants, as in an assembly).
    struct Probe;

    impl KernelTask for Probe {
        type Output = (&'static str, [f64; 3]);
        fn run<K: SmoothingKernel + ?Sized>(self, kernel: &K) -> Self::Output {
            (
                std::any::type_name::<K>(),
                kernel.gradient(black_box([0.3, -0.2, 0.1]), black_box(0.7), black_box(3)),
            )
        }
    }

    /// A kernel defined outside the crate's list: the cubic shape under another name.
    struct Outside;

    impl SmoothingKernel for Outside {
        fn name(&self) -> &'static str {
            "outside"
        }
        fn support(&self) -> f64 {
            CubicSpline.support()
        }
        fn shape(&self, r: f64) -> f64 {
            CubicSpline.shape(r)
        }
        fn shape_derivative(&self, r: f64) -> f64 {
            CubicSpline.shape_derivative(r)
        }
        fn unit_normalisation(&self, dim: usize) -> f64 {
            CubicSpline.unit_normalisation(dim)
        }
    }

    #[test]
    fn built_in_kernels_run_on_their_concrete_type_with_the_same_values() {
        let kernels: Vec<Box<dyn SmoothingKernel>> = vec![
            Box::new(CubicSpline),
            Box::new(Gaussian { sigma: 3.5 }),
            Box::new(WendlandC2),
            Box::new(WendlandC4),
            Box::new(QuinticSpline),
        ];
        for k in &kernels {
            let (ty, g) = with_concrete_kernel(k.as_ref(), Probe);
            assert!(!ty.contains("dyn"), "{}: ran on {ty}", k.name());
            let through_dyn = k.gradient(black_box([0.3, -0.2, 0.1]), black_box(0.7), black_box(3));
            assert_eq!(g, through_dyn, "{}", k.name());
        }
    }

    #[test]
    fn other_kernels_run_through_the_trait_object() {
        let (ty, g) = with_concrete_kernel(&Outside, Probe);
        assert!(ty.contains("dyn"), "ran on {ty}");
        let k: &dyn SmoothingKernel = &CubicSpline;
        assert_eq!(
            g,
            k.gradient(black_box([0.3, -0.2, 0.1]), black_box(0.7), black_box(3))
        );
    }
}
