//! Energy accounting. The kinetic energy at step n is the leapfrog mean
//! 1/2 m v(n-1/2).v(n+1/2) (exactly conserved with linear springs, so the undamped balance has
//! no drift), strain energies are evaluated at the step's positions, and works and
//! dissipations are summed with the trapezoid rule over each step, which is what that kinetic
//! energy obeys. The balance `kinetic + strain + dissipated - boundary work - external work`
//! stays at its initial value.

/// Energies in J of a world, cumulative terms since the world was built.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Energy {
    /// Translational plus rotational kinetic energy (inertial masses).
    pub kinetic: f64,
    /// Strain energy in the contact springs.
    pub contact_strain: f64,
    /// Strain energy in the parallel bonds.
    pub bond_strain: f64,
    /// Dissipated by Coulomb slip, booked directly (sliding force x slip displacement), cumulative.
    pub slip: f64,
    /// Contact energy not booked as strain or slip, cumulative: contact-bond break releases,
    /// strain left in springs that open within a step, and time-discretisation error. Small
    /// when the slip and strain books are right (the energy tests bound it).
    pub contact_residual: f64,
    /// Dissipated by normal dashpots, cumulative.
    pub viscous: f64,
    /// Dissipated by local damping, cumulative.
    pub damping: f64,
    /// Released by parallel-bond breaks, cumulative.
    pub bond_break: f64,
    /// Work done by walls on the balls, cumulative.
    pub boundary_work: f64,
    /// Work done by external forces, gravity and prescribed velocities, cumulative.
    pub external_work: f64,
}

impl Energy {
    /// The conserved combination (J): stored + dissipated - supplied.
    pub fn total(&self) -> f64 {
        self.kinetic
            + self.contact_strain
            + self.bond_strain
            + self.slip
            + self.contact_residual
            + self.viscous
            + self.damping
            + self.bond_break
            - self.boundary_work
            - self.external_work
    }

    /// Sum of the magnitudes of all terms (J), a scale for relative balance errors.
    pub fn scale(&self) -> f64 {
        self.kinetic.abs()
            + self.contact_strain.abs()
            + self.bond_strain.abs()
            + self.slip.abs()
            + self.contact_residual.abs()
            + self.viscous.abs()
            + self.damping.abs()
            + self.bond_break.abs()
            + self.boundary_work.abs()
            + self.external_work.abs()
    }
}

/// A cumulative work summed in midpoint form with its pending half-step (see module docs):
/// the trapezoid sum up to step n equals `mid - pending` up to a constant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Work {
    mid: f64,
    pending: f64,
}

impl Work {
    /// Adds one step's midpoint term and sets its pending half.
    pub fn add(&mut self, mid: f64, pending: f64) {
        self.mid += mid;
        self.pending = pending;
    }

    /// The cumulative work (J).
    pub fn value(&self) -> f64 {
        self.mid - self.pending
    }
}
