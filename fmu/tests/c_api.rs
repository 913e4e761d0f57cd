//! The FMI 2.0 C functions called as a master calls them: instantiation from the
//! resources, the calls in order, the FMU-state functions, and bad calls answered with a
//! status instead of a crash.

use bristle::fmi::{self, FmuConfig, FmuInputs, FmuModel};
use bristle::model::{Tire, DEFAULT_PARAMS_TOML};
use bristle_tire::*;
use std::ffi::CString;
use std::ptr::{null, null_mut};

/// A resources directory of a general-transient FMU (4 panels, 40 cells) in a temporary
/// directory, and the GUID of its description.
fn resources(tag: &str) -> (std::path::PathBuf, CString) {
    let dir = std::env::temp_dir().join(format!("bristle-fmu-c-api-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut c = FmuConfig::new(FmuModel::General, FmuInputs::Slips);
    (c.panels, c.cells) = (4, 40);
    let (_, guid) = fmi::model_description(&c, &Tire::default(), "test");
    c.guid = guid.clone();
    std::fs::write(dir.join(fmi::CONFIG_FILE), c.to_toml()).unwrap();
    std::fs::write(dir.join(fmi::PARAMS_FILE), DEFAULT_PARAMS_TOML).unwrap();
    (dir, CString::new(guid).unwrap())
}

fn uri(dir: &std::path::Path) -> CString {
    CString::new(format!("file://{}", dir.display()).replace(' ', "%20")).unwrap()
}

unsafe fn instantiate(dir: &std::path::Path, guid: &CString, kind: fmi2Type) -> fmi2Component {
    let name = CString::new("tire").unwrap();
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            kind,
            guid.as_ptr(),
            uri(dir).as_ptr(),
            null(),
            0,
            0,
        )
    }
}

const SIGMA_X: u32 = 1;
const V_R: u32 = 4;
const FX: u32 = 101;
const FY: u32 = 102;

#[test]
fn a_run_through_the_c_functions_with_a_saved_state() {
    let (dir, guid) = resources("run");
    unsafe {
        let c = instantiate(&dir, &guid, 1);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(
            fmi2SetReal(c, [V_R, 2].as_ptr(), 2, [20.0, -0.1].as_ptr()),
            fmi2OK
        );
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let mut out = [0.0; 2];
        let step = |k: usize, out: &mut [f64; 2]| {
            let sx = 0.04 * (k as f64 / 5.0).sin();
            assert_eq!(fmi2SetReal(c, &SIGMA_X, 1, &sx), fmi2OK);
            assert_eq!(fmi2DoStep(c, k as f64 * 1e-4, 1e-4, 1), fmi2OK);
            assert_eq!(
                fmi2GetReal(c, [FX, FY].as_ptr(), 2, out.as_mut_ptr()),
                fmi2OK
            );
            *out
        };
        for k in 0..10 {
            step(k, &mut out);
        }
        let mut state: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), fmi2OK);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), fmi2OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size),
            fmi2OK
        );
        let straight: Vec<[f64; 2]> = (10..30).map(|k| step(k, &mut out)).collect();
        assert!(straight[19][1] > 0.0);
        assert_eq!(fmi2SetFMUstate(c, state), fmi2OK);
        assert_eq!(
            (10..30).map(|k| step(k, &mut out)).collect::<Vec<_>>(),
            straight
        );
        // Overwrite the saved state in place, then free it.
        assert_eq!(fmi2GetFMUstate(c, &mut state), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), fmi2OK);
        assert!(state.is_null());
        let mut thawed: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut thawed),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(c, thawed), fmi2OK);
        assert_eq!(
            (10..30).map(|k| step(k, &mut out)).collect::<Vec<_>>(),
            straight
        );
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), fmi2OK);
        assert!((t - 30e-4).abs() < 1e-15);
        assert_eq!(fmi2FreeFMUstate(c, &mut thawed), fmi2OK);
        assert_eq!(fmi2Terminate(c), fmi2OK);
        assert_eq!(fmi2Reset(c), fmi2OK);
        fmi2FreeInstance(c);
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_calls_get_a_status_not_a_crash() {
    let (dir, guid) = resources("bad");
    unsafe {
        // Another FMU's GUID, Model Exchange, no resources: no instance.
        let other = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        assert!(instantiate(&dir, &other, 1).is_null());
        assert!(instantiate(&dir, &guid, 0).is_null());
        assert!(instantiate(&dir.join("missing"), &guid, 1).is_null());
        let name = CString::new("tire").unwrap();
        assert!(fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), null(), 0, 0).is_null());
        // Null instances and pointers.
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 1e-3, 0), fmi2Error);
        let c = instantiate(&dir, &guid, 1);
        assert_eq!(fmi2GetReal(c, null(), 1, null_mut()), fmi2Error);
        assert_eq!(fmi2GetReal(c, null(), 0, null_mut()), fmi2OK);
        // Out of order, unknown references, a NaN input, a bad parameter.
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Error);
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(c, &12345, 1, &mut x), fmi2Error);
        assert_eq!(fmi2SetReal(c, &SIGMA_X, 1, &f64::NAN), fmi2Error);
        assert_eq!(fmi2SetReal(c, &FX, 1, &1.0), fmi2Error);
        let kx = 207;
        assert_eq!(fmi2SetReal(c, &kx, 1, &-1.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(fmi2SetReal(c, &kx, 1, &3e7), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, -1.0, 0), fmi2Error);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 0), fmi2OK);
        // Not provided: derivatives, strings, interpolated inputs.
        assert_eq!(
            fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()),
            fmi2Error
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(c, null(), 0, null(), null()),
            fmi2Error
        );
        assert_eq!(fmi2GetString(c, null(), 0, null_mut()), fmi2OK);
        let mut bad: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, b"junk".as_ptr().cast(), 4, &mut bad),
            fmi2Error
        );
        assert!(bad.is_null());
        fmi2FreeInstance(c);
    }
    std::fs::remove_dir_all(dir).unwrap();
}
