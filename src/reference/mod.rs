//! Exact solutions used to validate the solver.
