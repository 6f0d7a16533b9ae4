//! The byte form of the tyre's discrete states and of its brush parameters in an FMU state, on the runtime's encoding.

use fmi_runtime::persist::{Persist, Reader, SnapshotError, Writer};

use crate::memory::{MemoryBrush, Patch, PatchLoads, Pose};
use crate::{Brush, Region, Surface};

impl Persist for Region {
    fn save(&self, w: &mut Writer) {
        w.put_u8(self.code() as i8 as u8);
    }
    fn load(r: &mut Reader) -> Result<Region, SnapshotError> {
        let byte = r.u8("a tyre region")?;
        Region::from_code(i32::from(byte as i8)).ok_or(SnapshotError::BadValue {
            what: "a tyre region",
            value: byte.into(),
        })
    }
}

impl Persist for Surface {
    fn save(&self, w: &mut Writer) {
        let index = Surface::ALL
            .iter()
            .position(|s| s == self)
            .expect("every surface is in ALL");
        w.put_u8(index as u8);
    }
    fn load(r: &mut Reader) -> Result<Surface, SnapshotError> {
        let byte = r.u8("a switching surface")?;
        Surface::ALL
            .get(usize::from(byte))
            .copied()
            .ok_or(SnapshotError::BadValue {
                what: "a switching surface",
                value: byte.into(),
            })
    }
}

fmi_runtime::persist_fields!(Brush {
    cornering_stiffness,
    sliding_force,
    a,
    sigma
});

fmi_runtime::persist_fields!(MemoryBrush {
    k,
    a,
    q_peak,
    cells
});
fmi_runtime::persist_fields!(Pose { p, heading });
impl Persist for Patch {
    fn save(&self, w: &mut Writer) {
        self.tips().to_vec().save(w);
        self.pose().save(w);
    }
    fn load(r: &mut Reader) -> Result<Patch, SnapshotError> {
        let tips = Vec::load(r)?;
        Ok(Patch::from_tips(tips, Pose::load(r)?))
    }
}
fmi_runtime::persist_fields!(PatchLoads {
    force,
    torque,
    sliding_fraction
});
