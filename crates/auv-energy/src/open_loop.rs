//! `auv-energy open-loop`: the vehicle under a constant body-frame force/moment.

use crate::{args, BadInput};
use anyhow::{Context, Result};
use auv_core::current::Uniform;
use auv_core::frames::{EulerTrig, EULER_SINGULARITY_COS};
use auv_core::integrate::Dynamics;
use auv_core::remus100::{Actuators, Remus100, Remus100Plant, Vector15};
use auv_core::sim::{run_open_loop_checked, Plant, Timing, TimingError};
use auv_core::vehicle::VehicleModel;
use auv_core::{Vector12, Vector3, Vector6};
use auv_io::limits::{MAX_RUN_ROWS as MAX_ROWS, MAX_RUN_STEPS as MAX_STEPS};
use auv_io::trajectory::{write_row, HEADER, TORPEDO_HEADER};
use std::io::Write;

/// Flags of `open-loop`.
#[derive(clap::Args, Debug)]
pub struct OpenLoopArgs {
    /// Vehicle: a preset name (bluerov2-heavy, bluerov2-heavy-wu2018, remus100) or a vehicle
    /// file.
    #[arg(long, value_name = "NAME|FILE")]
    vehicle: String,
    /// Constant body-frame force and moment (N, N m) [default: 0,0,0,0,0,0]; a thruster
    /// vehicle only.
    #[arg(long, value_name = "X,Y,Z,K,M,N", value_parser = |s: &str| args::numbers_within::<6>(s, 1e7, "N, N m"), allow_hyphen_values = true)]
    tau: Option<[f64; 6]>,
    /// Torpedo (remus100): constant tail-rudder command (deg, positive turns to starboard;
    /// the fin saturates at 15 deg) [default: 0].
    #[arg(long, value_name = "DEG", value_parser = |s: &str| args::within(s, -90.0, 90.0, "deg"), allow_hyphen_values = true)]
    rudder_deg: Option<f64>,
    /// Torpedo (remus100): constant stern-plane command (deg, positive dives) [default: 0].
    #[arg(long, value_name = "DEG", value_parser = |s: &str| args::within(s, -90.0, 90.0, "deg"), allow_hyphen_values = true)]
    stern_deg: Option<f64>,
    /// Torpedo (remus100): constant propeller command (rpm; saturates at 1525) [default: 0].
    #[arg(long, value_name = "RPM", value_parser = |s: &str| args::within(s, -1e4, 1e4, "rpm"), allow_hyphen_values = true)]
    rpm: Option<f64>,
    /// Torpedo (remus100): initial actuator states: rudder (rad), stern planes (rad), propeller
    /// (rpm) [default: 0,0,0: fins centred, propeller stopped].
    #[arg(long, value_name = "DELTA_R_RAD,DELTA_S_RAD,N_RPM", value_parser = |s: &str| args::numbers_within::<3>(s, 1e4, "rad, rad, rpm"), allow_hyphen_values = true)]
    actuators0: Option<[f64; 3]>,
    /// Uniform current over ground, NED (m/s).
    #[arg(long, value_name = "N,E,D", value_parser = |s: &str| args::numbers_within::<3>(s, 10.0, "m/s: no ocean current is faster"), allow_hyphen_values = true, default_value = "0,0,0")]
    current: [f64; 3],
    /// Initial NED position (m) and zyx Euler angles (rad).
    #[arg(long, value_name = "x,y,z,phi,theta,psi", value_parser = |s: &str| args::numbers_within::<6>(s, 2e7, "m, rad"), allow_hyphen_values = true, default_value = "0,0,0,0,0,0")]
    eta0: [f64; 6],
    /// Initial body velocity over ground (m/s, rad/s).
    #[arg(long, value_name = "u,v,w,p,q,r", value_parser = |s: &str| args::numbers_within::<6>(s, 20.0, "m/s, rad/s"), allow_hyphen_values = true, default_value = "0,0,0,0,0,0")]
    nu0: [f64; 6],
    /// Simulated time (s).
    #[arg(long, value_name = "S", value_parser = |s: &str| args::within(s, 0.0, 1e9, "about 32 years at most"), allow_hyphen_values = true)]
    duration: f64,
    /// Integration step (s), fixed-step RK4.
    #[arg(long, value_name = "S", value_parser = |s: &str| args::within(s, 1e-9, 10.0, "an integration step of the vehicle"), allow_hyphen_values = true, default_value = "0.01")]
    dt: f64,
    /// Output interval (s), a whole multiple of --dt.
    #[arg(long, value_name = "S", value_parser = args::positive, allow_hyphen_values = true, default_value = "0.1")]
    every: f64,
    /// Output CSV file, or - for standard output.
    #[arg(long, value_name = "FILE|-", default_value = "-")]
    output: String,
    /// Run even beyond the limits on steps and output size (see `--help` of the README).
    #[arg(long)]
    allow_large: bool,
}

/// Bytes of one output row, about (13 numbers in shortest round-trip form).
const ROW_BYTES: f64 = 250.0;

/// Runs `open-loop`.
pub fn run(a: OpenLoopArgs) -> Result<()> {
    let file = auv_io::load_vehicle_file(&a.vehicle).context("--vehicle")?;
    // A torpedo by its kind: the preset or any `kind = "torpedo"` file (its hull is the
    // REMUS 100's, the only torpedo model).
    let torpedo = file.torpedo.is_some();
    let torpedo_flags = [
        ("--rudder-deg", a.rudder_deg.is_some()),
        ("--stern-deg", a.stern_deg.is_some()),
        ("--rpm", a.rpm.is_some()),
        ("--actuators0", a.actuators0.is_some()),
    ];
    if torpedo && a.tau.is_some() {
        return Err(BadInput(
            "--tau: a torpedo (remus100) is driven by --rudder-deg, --stern-deg and --rpm, not by a force".into(),
        )
        .into());
    }
    if let Some((flag, _)) = torpedo_flags.iter().find(|(_, given)| !torpedo && *given) {
        return Err(BadInput(format!(
            "{flag}: only for a torpedo (--vehicle remus100, or a kind = \"torpedo\" file); a thruster vehicle takes --tau"
        ))
        .into());
    }
    let timing = Timing::new(a.dt, a.every, a.duration).map_err(|e| {
        let flag = match e {
            TimingError::Step(_) => "--dt",
            TimingError::Every { .. } => "--every",
            TimingError::Duration(_) => "--duration",
        };
        BadInput(format!("{flag}: {e}"))
    })?;
    let steps = a.duration / a.dt;
    let rows = a.duration / a.every;
    if !a.allow_large && (steps > MAX_STEPS || rows > MAX_ROWS) {
        return Err(BadInput(format!(
            "--duration {} with --dt {} and --every {}: {} steps and {} rows (about {:.1} GB of CSV), beyond the limits of {MAX_STEPS:e} steps and {MAX_ROWS:e} rows; pass --allow-large to run it anyway",
            auv_io::limits::num(a.duration),
            auv_io::limits::num(a.dt),
            auv_io::limits::num(a.every),
            auv_io::limits::num(steps.ceil()),
            auv_io::limits::num(rows.ceil()),
            rows * ROW_BYTES / 1e9
        ))
        .into());
    }
    let theta0 = a.eta0[4];
    if EulerTrig::new(0.0, theta0, 0.0).cth < EULER_SINGULARITY_COS {
        return Err(BadInput(format!(
            "--eta0: pitch theta = {theta0} rad must lie inside (-90, 90) deg, away from the Euler-angle singularity"
        ))
        .into());
    }
    if torpedo {
        return run_torpedo(&a, timing);
    }
    let model = VehicleModel::new(file.params).map_err(|e| BadInput(e.to_string()))?;
    // RK4 is stable for steps the vehicle's fastest mode allows (as `simulate` checks).
    let (plant_rate, _) =
        auv_core::sim::stability::rates(&model, &auv_core::control::tracking::Gains::default());
    auv_core::sim::stability::check_rates(plant_rate, (0.0, 0), a.dt, a.dt)
        .map_err(|e| BadInput(format!("--dt: {e}")))?;
    let plant = Plant::new(
        &model,
        Uniform::new(Vector3::from(a.current)),
        Vector6::from(a.tau.unwrap_or([0.0; 6])),
    );
    let mut x0 = Vector12::zeros();
    x0.fixed_rows_mut::<6>(0).copy_from(&Vector6::from(a.eta0));
    x0.fixed_rows_mut::<6>(6).copy_from(&Vector6::from(a.nu0));
    write_trajectory(&a, HEADER, &plant, x0, timing)
}

/// The REMUS 100 under constant actuator commands, its actuators' states as three more columns.
fn run_torpedo(a: &OpenLoopArgs, timing: Timing) -> Result<()> {
    let [n, e, d] = a.current;
    if d != 0.0 {
        return Err(BadInput(format!(
            "--current: the torpedo model takes a horizontal current (its reference does); the down component {d} m/s must be 0"
        ))
        .into());
    }
    let model = Remus100::new();
    let plant = Remus100Plant::in_current_north_east(
        &model,
        Actuators {
            rudder_rad: a.rudder_deg.unwrap_or(0.0).to_radians(),
            stern_rad: a.stern_deg.unwrap_or(0.0).to_radians(),
            propeller_rpm: a.rpm.unwrap_or(0.0),
        },
        (n, e),
    );
    let mut x0 = Vector15::zeros();
    for i in 0..6 {
        x0[i] = a.eta0[i];
        x0[6 + i] = a.nu0[i];
    }
    let [r0, s0, n0] = a.actuators0.unwrap_or([0.0; 3]);
    (x0[12], x0[13], x0[14]) = (r0, s0, n0);
    write_trajectory(a, TORPEDO_HEADER, &plant, x0, timing)
}

/// Integrates `plant` from `x0` and writes the trajectory (to a file under a temporary name,
/// renamed when the run is over, or to standard output).
fn write_trajectory<D: Dynamics<N>, const N: usize>(
    a: &OpenLoopArgs,
    header: &str,
    plant: &D,
    x0: auv_core::nalgebra::SVector<f64, N>,
    timing: Timing,
) -> Result<()>
where
    D::Error: std::error::Error + Send + Sync + 'static,
{
    // A file is written under a temporary name and renamed when the run is over (with the
    // rows up to a fault, if one stopped it).
    let mut file = None;
    let mut out: Box<dyn Write> = if a.output == "-" {
        Box::new(std::io::BufWriter::new(std::io::stdout().lock()))
    } else {
        let f = auv_io::output::AtomicFile::create(std::path::Path::new(&a.output))
            .map_err(|e| BadInput(format!("--output: cannot create {}: {e}", a.output)))?;
        file = Some(f);
        Box::new(std::io::sink())
    };
    let mut io_result = Ok(());
    let sim = {
        let w: &mut dyn Write = match file.as_mut() {
            Some(f) => f,
            None => &mut out,
        };
        writeln!(w, "{header}")?;
        let sim = run_open_loop_checked(plant, x0, timing, |t, x| {
            if io_result.is_ok() {
                io_result = write_row(w, t, x);
            }
        });
        io_result.context("writing the trajectory")?;
        w.flush().context("writing the trajectory")?;
        sim
    };
    if let Some(f) = file {
        f.commit().context("writing the trajectory")?;
    }
    sim.context("the simulation stopped")?;
    Ok(())
}
