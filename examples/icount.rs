//! A fixed C-ABI workload for instruction counts, which are stable where wall times are not: the default
//! experiment's 10,000 communication steps of 1 ms (each with an fmi2GetReal of the three states), then 100,000
//! steps of 1 ns that end inside the current internal step. Run it under callgrind and read the inclusive cost
//! of `fmi2DoStep` and `fmi2GetReal`:
//!
//! ```sh
//! cargo xtask bundle && cargo build --release --example icount
//! CASTER_WHEEL_FMU=target/fmu/CasterWheel.fmu valgrind --tool=callgrind --callgrind-out-file=cg.out \
//!     target/release/examples/icount
//! callgrind_annotate --inclusive=yes cg.out | grep -E '\?\?\?:fmi2(DoStep|GetReal) '
//! ```

#[path = "../tests/support/mod.rs"]
mod support;

use caster_wheel::variables::RealVar;
use support::fmi2::raw::Inst;

fn main() {
    let inst = Inst::new(false);
    assert_eq!(inst.setup(None), 0);
    assert_eq!(inst.enter_init(), 0);
    assert_eq!(inst.exit_init(), 0);
    let states = [RealVar::psi.vr(), RealVar::Omega.vr(), RealVar::qL.vr()];
    let mut psi_sum = 0.0;
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        assert_eq!(inst.do_step(t, (k + 1) as f64 * 1e-3 - t), 0);
        psi_sum += inst.get_real(&states).1[0];
    }
    for k in 0..100_000 {
        let t = 10.0 + k as f64 * 1e-9;
        assert_eq!(inst.do_step(t, 1e-9), 0);
    }
    println!("sum of psi over the 1 ms points: {psi_sum}");
}
