//! Every numeric key of the Magic Formula 5.2 (`FITTYP = 6`) and 6.1 (`FITTYP = 61`) property
//! files, in the order and sections of the standard templates, with its neutral value (the
//! value that switches the effect off, or a placeholder where the key describes something
//! the brush model does not have) and its one-line meaning.
//!
//! The string keys ([MDI_HEADER], [UNITS], `PROPERTY_FILE_FORMAT`, `TYRESIDE`) and the
//! [SHAPE] table are written by [`super::tir`].

/// Which property-file versions carry a key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Versions {
    /// MF 5.2 and MF 6.1.
    Both,
    /// MF 5.2 (`FITTYP = 6`) only.
    V52,
    /// MF 6.1 (`FITTYP = 61`) only.
    V61,
}

/// One numeric key of a property file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyDef {
    /// The section, without brackets, e.g. `LONGITUDINAL_COEFFICIENTS`.
    pub section: &'static str,
    /// The key, e.g. `PCX1`.
    pub name: &'static str,
    /// The versions whose template has it.
    pub versions: Versions,
    /// Its neutral value.
    pub neutral: f64,
    /// Its meaning (the file's `$` comment), with its unit.
    pub doc: &'static str,
}

macro_rules! keys {
    ($( [$sec:literal] $( $name:ident $ver:ident $def:literal $doc:literal; )* )*) => {
        /// The numeric keys, one variant each, in the order of [`KEYS`].
        #[allow(non_camel_case_types, reason = "the keys' names are those of the files")]
        #[allow(clippy::upper_case_acronyms, reason = "the keys' names are those of the files")]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(usize)]
        pub enum K {
            $($(
                #[doc = $doc]
                $name,
            )*)*
        }
        /// The numeric keys, in the templates' order.
        pub const KEYS: &[KeyDef] = &[
            $($( KeyDef {
                section: $sec,
                name: stringify!($name),
                versions: Versions::$ver,
                neutral: $def,
                doc: $doc,
            }, )*)*
        ];
        /// The variants of [`K`], in the order of [`KEYS`].
        pub const ALL_KEYS: &[K] = &[ $($( K::$name, )*)* ];
    };
}

keys! {
    ["MODEL"]
    FITTYP Both 6.0 "Magic Formula version number";
    USE_MODE Both 4.0 "Tyre use mode switch: 4 = combined force/moment, steady state";
    LONGVL Both 16.7 "Reference speed (m/s; the brush model has no speed dependence)";
    VXLOW Both 1.0 "Lower boundary of slip calculation (m/s)";
    ROAD_INCREMENT V61 0.01 "Increment in road sampling (m)";
    ROAD_DIRECTION V61 1.0 "Direction of travelled distance";
    ["DIMENSION"]
    UNLOADED_RADIUS Both 0.3 "Free tyre radius (m)";
    WIDTH Both 0.2 "Nominal section width of the tyre (m)";
    ASPECT_RATIO Both 0.5 "Nominal aspect ratio (placeholder)";
    RIM_RADIUS Both 0.2 "Nominal rim radius (m, placeholder)";
    RIM_WIDTH Both 0.15 "Rim width (m, placeholder)";
    ["OPERATING_CONDITIONS"]
    INFLPRES V61 200000.0 "Tyre inflation pressure (Pa; = NOMPRES: no pressure effect)";
    NOMPRES V61 200000.0 "Nominal inflation pressure (Pa, placeholder)";
    ["TIRE_CONDITIONS"]
    IP V52 200000.0 "Inflation pressure (Pa; = IP_NOM: no pressure effect)";
    IP_NOM V52 200000.0 "Nominal inflation pressure (Pa, placeholder)";
    ["INERTIA"]
    MASS V61 10.0 "Tyre mass (kg, placeholder)";
    IXX V61 0.4 "Tyre diametral moment of inertia (kg m^2, placeholder)";
    IYY V61 0.7 "Tyre polar moment of inertia (kg m^2, placeholder)";
    BELT_MASS V61 7.0 "Belt mass (kg, placeholder)";
    BELT_IXX V61 0.3 "Belt diametral moment of inertia (kg m^2, placeholder)";
    BELT_IYY V61 0.6 "Belt polar moment of inertia (kg m^2, placeholder)";
    GRAVITY V61 -9.81 "Gravity acting on belt in Z direction (m/s^2)";
    ["VERTICAL"]
    FNOMIN Both 4000.0 "Nominal wheel load (N)";
    VERTICAL_STIFFNESS Both 200000.0 "Tyre vertical stiffness (N/m; a placeholder without load.cz)";
    VERTICAL_DAMPING Both 50.0 "Tyre vertical damping (N s/m, placeholder)";
    MC_CONTOUR_A V61 0.0 "Motorcycle contour ellipse A (0: not a motorcycle contour)";
    MC_CONTOUR_B V61 0.0 "Motorcycle contour ellipse B";
    BREFF Both 8.4 "Low load stiffness of effective rolling radius (placeholder)";
    DREFF Both 0.27 "Peak value of effective rolling radius (placeholder)";
    FREFF Both 0.07 "High load stiffness of effective rolling radius (placeholder)";
    Q_RE0 V61 1.0 "Ratio of free tyre radius with nominal tyre radius";
    Q_V1 V61 0.0 "Tyre radius increase with speed";
    Q_V2 V61 0.0 "Vertical stiffness increase with speed";
    Q_FZ2 V61 0.0 "Quadratic term in load vs. deflection";
    Q_FCX V61 0.0 "Longitudinal force influence on vertical stiffness";
    Q_FCY V61 0.0 "Lateral force influence on vertical stiffness";
    Q_CAM V61 0.0 "Stiffness reduction due to camber";
    PFZ1 V61 0.0 "Pressure effect on vertical stiffness";
    BOTTOM_OFFST V61 0.01 "Distance to rim when bottoming starts to occur (m)";
    BOTTOM_STIFF V61 2000000.0 "Vertical stiffness of bottomed tyre (N/m)";
    ["STRUCTURAL"]
    LONGITUDINAL_STIFFNESS V61 1.0e6 "Tyre overall longitudinal stiffness (N/m)";
    LATERAL_STIFFNESS V61 1.0e6 "Tyre overall lateral stiffness (N/m)";
    YAW_STIFFNESS V61 5000.0 "Tyre overall yaw stiffness (N m/rad, placeholder)";
    FREQ_LONG V61 80.0 "Undamped frequency fore/aft and vertical mode (Hz, placeholder)";
    FREQ_LAT V61 40.0 "Undamped frequency lateral mode (Hz, placeholder)";
    FREQ_YAW V61 50.0 "Undamped frequency yaw and camber mode (Hz, placeholder)";
    FREQ_WINDUP V61 70.0 "Undamped frequency wind-up mode (Hz, placeholder)";
    DAMP_LONG V61 0.04 "Dimensionless damping fore/aft and vertical mode";
    DAMP_LAT V61 0.04 "Dimensionless damping lateral mode";
    DAMP_YAW V61 0.04 "Dimensionless damping yaw and camber mode";
    DAMP_WINDUP V61 0.04 "Dimensionless damping wind-up mode";
    DAMP_RESIDUAL V61 0.002 "Residual damping (proportional to stiffness)";
    DAMP_VLOW V61 0.001 "Additional low speed damping (proportional to stiffness)";
    Q_BVX V61 0.0 "Load and speed influence on in-plane translation stiffness";
    Q_BVT V61 0.0 "Load and speed influence on in-plane rotation stiffness";
    PCFX1 V61 0.0 "Longitudinal stiffness vertical deflection dependency, linear";
    PCFX2 V61 0.0 "Longitudinal stiffness vertical deflection dependency, quadratic";
    PCFX3 V61 0.0 "Longitudinal stiffness pressure dependency";
    PCFY1 V61 0.0 "Lateral stiffness vertical deflection dependency, linear";
    PCFY2 V61 0.0 "Lateral stiffness vertical deflection dependency, quadratic";
    PCFY3 V61 0.0 "Lateral stiffness pressure dependency";
    PCMZ1 V61 0.0 "Yaw stiffness pressure dependency";
    ["CONTACT_PATCH"]
    Q_RA1 V61 0.5 "Square root term in contact length equation (placeholder)";
    Q_RA2 V61 1.0 "Linear term in contact length equation (placeholder)";
    Q_RB1 V61 1.0 "Root term in contact width equation (placeholder)";
    Q_RB2 V61 -1.0 "Linear term in contact width equation (placeholder)";
    ELLIPS_SHIFT V61 0.8 "Scaling of distance between front and rear ellipsoid";
    ELLIPS_LENGTH V61 1.0 "Semi major axis of ellipsoid";
    ELLIPS_HEIGHT V61 1.0 "Semi minor axis of ellipsoid";
    ELLIPS_ORDER V61 1.8 "Order of ellipsoid";
    ELLIPS_MAX_STEP V61 0.025 "Maximum height of road step (m)";
    ELLIPS_NWIDTH V61 10.0 "Number of parallel ellipsoids";
    ELLIPS_NLENGTH V61 10.0 "Number of ellipsoids at sides of contact patch";
    ["INFLATION_PRESSURE_RANGE"]
    PRESMIN V61 100000.0 "Minimum valid tyre inflation pressure (Pa)";
    PRESMAX V61 300000.0 "Maximum valid tyre inflation pressure (Pa)";
    ["VERTICAL_FORCE_RANGE"]
    FZMIN Both 0.0 "Minimum allowed wheel load (N)";
    FZMAX Both 8000.0 "Maximum allowed wheel load (N)";
    ["LONG_SLIP_RANGE"]
    KPUMIN Both -0.5 "Minimum valid wheel slip";
    KPUMAX Both 0.5 "Maximum valid wheel slip";
    ["SLIP_ANGLE_RANGE"]
    ALPMIN Both -0.5 "Minimum valid slip angle (rad)";
    ALPMAX Both 0.5 "Maximum valid slip angle (rad)";
    ["INCLINATION_ANGLE_RANGE"]
    CAMMIN Both -0.1 "Minimum valid camber angle (rad)";
    CAMMAX Both 0.1 "Maximum valid camber angle (rad)";
    ["SCALING_COEFFICIENTS"]
    LFZO Both 1.0 "Scale factor of nominal (rated) load";
    LCX Both 1.0 "Scale factor of Fx shape factor";
    LMUX Both 1.0 "Scale factor of Fx peak friction coefficient";
    LEX Both 1.0 "Scale factor of Fx curvature factor";
    LKX Both 1.0 "Scale factor of Fx slip stiffness";
    LHX Both 1.0 "Scale factor of Fx horizontal shift";
    LVX Both 1.0 "Scale factor of Fx vertical shift";
    LGAX V52 1.0 "Scale factor of camber for Fx";
    LCY Both 1.0 "Scale factor of Fy shape factor";
    LMUY Both 1.0 "Scale factor of Fy peak friction coefficient";
    LEY Both 1.0 "Scale factor of Fy curvature factor";
    LKY Both 1.0 "Scale factor of Fy cornering stiffness";
    LKYC V61 1.0 "Scale factor of Fy camber stiffness";
    LKZC V61 1.0 "Scale factor of Mz camber stiffness";
    LHY Both 1.0 "Scale factor of Fy horizontal shift";
    LVY Both 1.0 "Scale factor of Fy vertical shift";
    LGAY V52 1.0 "Scale factor of camber for Fy";
    LTR Both 1.0 "Scale factor of peak of pneumatic trail";
    LRES Both 1.0 "Scale factor for offset of residual torque";
    LGAZ V52 1.0 "Scale factor of camber for Mz";
    LXAL Both 1.0 "Scale factor of alpha influence on Fx";
    LYKA Both 1.0 "Scale factor of kappa influence on Fy";
    LVYKA Both 1.0 "Scale factor of kappa induced Fy";
    LS Both 1.0 "Scale factor of moment arm of Fx";
    LSGKP V52 1.0 "Scale factor of relaxation length of Fx";
    LSGAL V52 1.0 "Scale factor of relaxation length of Fy";
    LGYR V52 1.0 "Scale factor of gyroscopic torque";
    LMX Both 1.0 "Scale factor of overturning couple";
    LVMX Both 1.0 "Scale factor of Mx vertical shift";
    LMY Both 1.0 "Scale factor of rolling resistance torque";
    LMP V61 1.0 "Scale factor of parking moment";
    ["LONGITUDINAL_COEFFICIENTS"]
    PCX1 Both 1.6 "Shape factor Cfx for longitudinal force";
    PDX1 Both 1.0 "Longitudinal friction Mux at Fznom";
    PDX2 Both 0.0 "Variation of friction Mux with load";
    PDX3 Both 0.0 "Variation of friction Mux with camber squared";
    PEX1 Both 0.0 "Longitudinal curvature Efx at Fznom";
    PEX2 Both 0.0 "Variation of curvature Efx with load";
    PEX3 Both 0.0 "Variation of curvature Efx with load squared";
    PEX4 Both 0.0 "Factor in curvature Efx while driving";
    PKX1 Both 20.0 "Longitudinal slip stiffness Kfx/Fz at Fznom";
    PKX2 Both 0.0 "Variation of slip stiffness Kfx/Fz with load";
    PKX3 Both 0.0 "Exponent in slip stiffness Kfx/Fz with load";
    PHX1 Both 0.0 "Horizontal shift Shx at Fznom";
    PHX2 Both 0.0 "Variation of shift Shx with load";
    PVX1 Both 0.0 "Vertical shift Svx/Fz at Fznom";
    PVX2 Both 0.0 "Variation of shift Svx/Fz with load";
    PPX1 V61 0.0 "Linear pressure effect on slip stiffness";
    PPX2 V61 0.0 "Quadratic pressure effect on slip stiffness";
    PPX3 V61 0.0 "Linear pressure effect on longitudinal friction";
    PPX4 V61 0.0 "Quadratic pressure effect on longitudinal friction";
    RBX1 Both 10.0 "Slope factor for combined slip Fx reduction";
    RBX2 Both 0.0 "Variation of slope Fx reduction with kappa";
    RBX3 V61 0.0 "Influence of camber on stiffness for Fx combined";
    RCX1 Both 1.0 "Shape factor for combined slip Fx reduction";
    REX1 Both 0.0 "Curvature factor of combined Fx";
    REX2 Both 0.0 "Curvature factor of combined Fx with load";
    RHX1 Both 0.0 "Shift factor for combined slip Fx reduction";
    PTX1 V52 0.0 "Relaxation length SigKap0/Fz at Fznom (per R0)";
    PTX2 V52 0.0 "Variation of SigKap0/Fz with load";
    PTX3 V52 0.0 "Variation of SigKap0/Fz with exponent of load";
    ["OVERTURNING_COEFFICIENTS"]
    QSX1 Both 0.0 "Overturning moment offset";
    QSX2 Both 0.0 "Camber induced overturning couple";
    QSX3 Both 0.0 "Fy induced overturning couple";
    QSX4 Both 0.0 "Mixed load, lateral force and camber on Mx";
    QSX5 Both 0.0 "Load effect on Mx with lateral force and camber";
    QSX6 Both 0.0 "B-factor of load with Mx";
    QSX7 Both 0.0 "Camber with load on Mx";
    QSX8 Both 0.0 "Lateral force with load on Mx";
    QSX9 Both 0.0 "B-factor of lateral force with load on Mx";
    QSX10 Both 0.0 "Vertical force with camber on Mx";
    QSX11 Both 0.0 "B-factor of vertical force with camber on Mx";
    QSX12 V61 0.0 "Camber squared induced overturning moment";
    QSX13 V61 0.0 "Lateral force induced overturning moment";
    QSX14 V61 0.0 "Lateral force induced overturning moment with camber";
    PPMX1 V61 0.0 "Influence of inflation pressure on overturning moment";
    ["LATERAL_COEFFICIENTS"]
    PCY1 Both 1.3 "Shape factor Cfy for lateral forces";
    PDY1 Both 1.0 "Lateral friction Muy";
    PDY2 Both 0.0 "Variation of friction Muy with load";
    PDY3 Both 0.0 "Variation of friction Muy with squared camber";
    PEY1 Both 0.0 "Lateral curvature Efy at Fznom";
    PEY2 Both 0.0 "Variation of curvature Efy with load";
    PEY3 Both 0.0 "Zero order camber dependency of curvature Efy";
    PEY4 Both 0.0 "Variation of curvature Efy with camber";
    PEY5 V61 0.0 "Variation of curvature Efy with camber squared";
    PKY1 Both -20.0 "Maximum value of stiffness Kfy/Fznom";
    PKY2 Both 1.0 "Load at which Kfy reaches maximum value (per Fznom)";
    PKY3 Both 0.0 "Variation of Kfy/Fznom with camber";
    PKY4 V61 2.0 "Curvature of stiffness Kfy";
    PKY5 V61 0.0 "Peak stiffness variation with camber squared";
    PKY6 V61 0.0 "Fy camber stiffness factor";
    PKY7 V61 0.0 "Vertical load dependency of camber stiffness";
    PHY1 Both 0.0 "Horizontal shift Shy at Fznom";
    PHY2 Both 0.0 "Variation of shift Shy with load";
    PHY3 V52 0.0 "Variation of shift Shy with camber";
    PVY1 Both 0.0 "Vertical shift in Svy/Fz at Fznom";
    PVY2 Both 0.0 "Variation of shift Svy/Fz with load";
    PVY3 Both 0.0 "Variation of shift Svy/Fz with camber";
    PVY4 Both 0.0 "Variation of shift Svy/Fz with camber and load";
    PPY1 V61 0.0 "Pressure effect on cornering stiffness magnitude";
    PPY2 V61 0.0 "Pressure effect on location of cornering stiffness peak";
    PPY3 V61 0.0 "Linear pressure effect on lateral friction";
    PPY4 V61 0.0 "Quadratic pressure effect on lateral friction";
    PPY5 V61 0.0 "Influence of inflation pressure on camber stiffness";
    RBY1 Both 10.0 "Slope factor for combined Fy reduction";
    RBY2 Both 0.0 "Variation of slope Fy reduction with alpha";
    RBY3 Both 0.0 "Shift term for alpha in slope Fy reduction";
    RBY4 V61 0.0 "Influence of camber on stiffness of Fy combined";
    RCY1 Both 1.0 "Shape factor for combined Fy reduction";
    REY1 Both 0.0 "Curvature factor of combined Fy";
    REY2 Both 0.0 "Curvature factor of combined Fy with load";
    RHY1 Both 0.0 "Shift factor for combined Fy reduction";
    RHY2 Both 0.0 "Shift factor for combined Fy reduction with load";
    RVY1 Both 0.0 "Kappa induced side force Svyk/Muy*Fz at Fznom";
    RVY2 Both 0.0 "Variation of Svyk/Muy*Fz with load";
    RVY3 Both 0.0 "Variation of Svyk/Muy*Fz with camber";
    RVY4 Both 0.0 "Variation of Svyk/Muy*Fz with alpha";
    RVY5 Both 0.0 "Variation of Svyk/Muy*Fz with kappa";
    RVY6 Both 0.0 "Variation of Svyk/Muy*Fz with atan(kappa)";
    PTY1 V52 0.0 "Peak value of relaxation length SigAlp0/R0";
    PTY2 V52 1.0 "Value of Fz/Fznom where SigAlp0 is extreme";
    ["ROLLING_COEFFICIENTS"]
    QSY1 Both 0.0 "Rolling resistance torque coefficient";
    QSY2 Both 0.0 "Rolling resistance torque depending on Fx";
    QSY3 Both 0.0 "Rolling resistance torque depending on speed";
    QSY4 Both 0.0 "Rolling resistance torque depending on speed ^4";
    QSY5 Both 0.0 "Rolling resistance torque depending on camber squared";
    QSY6 Both 0.0 "Rolling resistance torque depending on load and camber squared";
    QSY7 Both 0.0 "Rolling resistance torque coefficient load dependency";
    QSY8 Both 0.0 "Rolling resistance torque coefficient pressure dependency";
    ["ALIGNING_COEFFICIENTS"]
    QBZ1 Both 10.0 "Trail slope factor for trail Bpt at Fznom";
    QBZ2 Both 0.0 "Variation of slope Bpt with load";
    QBZ3 Both 0.0 "Variation of slope Bpt with load squared";
    QBZ4 Both 0.0 "Variation of slope Bpt with camber";
    QBZ5 Both 0.0 "Variation of slope Bpt with absolute camber";
    QBZ9 Both 0.0 "Slope factor Br of residual torque Mzr";
    QBZ10 Both 0.0 "Slope factor Br of residual torque Mzr";
    QCZ1 Both 1.2 "Shape factor Cpt for pneumatic trail";
    QDZ1 Both 0.1 "Peak trail Dpt = Dpt*(Fz/Fznom*R0)";
    QDZ2 Both 0.0 "Variation of peak Dpt with load";
    QDZ3 Both 0.0 "Variation of peak Dpt with camber";
    QDZ4 Both 0.0 "Variation of peak Dpt with camber squared";
    QDZ6 Both 0.0 "Peak residual torque Dmr = Dmr/(Fz*R0)";
    QDZ7 Both 0.0 "Variation of peak factor Dmr with load";
    QDZ8 Both 0.0 "Variation of peak factor Dmr with camber";
    QDZ9 Both 0.0 "Variation of peak factor Dmr with camber and load";
    QDZ10 V61 0.0 "Variation of peak factor Dmr with camber squared";
    QDZ11 V61 0.0 "Variation of Dmr with camber squared and load";
    QEZ1 Both 0.0 "Trail curvature Ept at Fznom";
    QEZ2 Both 0.0 "Variation of curvature Ept with load";
    QEZ3 Both 0.0 "Variation of curvature Ept with load squared";
    QEZ4 Both 0.0 "Variation of curvature Ept with sign of Alpha-t";
    QEZ5 Both 0.0 "Variation of Ept with camber and sign Alpha-t";
    QHZ1 Both 0.0 "Trail horizontal shift Sht at Fznom";
    QHZ2 Both 0.0 "Variation of shift Sht with load";
    QHZ3 Both 0.0 "Variation of shift Sht with camber";
    QHZ4 Both 0.0 "Variation of shift Sht with camber and load";
    SSZ1 Both 0.0 "Nominal value of s/R0: effect of Fx on Mz";
    SSZ2 Both 0.0 "Variation of distance s/R0 with Fy/Fznom";
    SSZ3 Both 0.0 "Variation of distance s/R0 with camber";
    SSZ4 Both 0.0 "Variation of distance s/R0 with load and camber";
    QTZ1 V52 0.0 "Gyration torque constant";
    MBELT V52 0.0 "Belt mass of the wheel (kg)";
    PPZ1 V61 0.0 "Linear pressure effect on pneumatic trail";
    PPZ2 V61 0.0 "Influence of inflation pressure on residual aligning torque";
    ["TURNSLIP_COEFFICIENTS"]
    PDXP1 V61 0.4 "Peak Fx reduction due to spin parameter (turn slip off: USE_MODE 4)";
    PDXP2 V61 0.0 "Peak Fx reduction due to spin with varying load parameter";
    PDXP3 V61 0.0 "Peak Fx reduction due to spin with kappa parameter";
    PKYP1 V61 1.0 "Cornering stiffness reduction due to spin";
    PDYP1 V61 0.4 "Peak Fy reduction due to spin parameter";
    PDYP2 V61 0.0 "Peak Fy reduction due to spin with varying load parameter";
    PDYP3 V61 0.0 "Peak Fy reduction due to spin with alpha parameter";
    PDYP4 V61 0.0 "Peak Fy reduction with square root of spin parameter";
    PHYP1 V61 1.0 "Fy-alpha curve lateral shift limitation";
    PHYP2 V61 0.15 "Fy-alpha curve maximum lateral shift parameter";
    PHYP3 V61 0.0 "Fy-alpha curve maximum lateral shift varying with load parameter";
    PHYP4 V61 -4.0 "Fy-alpha curve maximum lateral shift parameter";
    PECP1 V61 0.5 "Camber w.r.t. spin reduction factor parameter in camber stiffness";
    PECP2 V61 0.0 "Camber w.r.t. spin reduction factor varying with load parameter";
    QDTP1 V61 10.0 "Pneumatic trail reduction factor due to turn slip parameter";
    QCRP1 V61 0.2 "Turning moment at constant turning and zero forward speed parameter";
    QCRP2 V61 0.1 "Turn slip moment (at alpha = 90 deg) parameter for increase with spin";
    QBRP1 V61 0.1 "Residual (spin) torque reduction factor parameter due to side slip";
    QDRP1 V61 1.0 "Turn slip moment peak magnitude parameter";
}

impl K {
    /// The key's entry in [`KEYS`].
    pub fn def(self) -> &'static KeyDef {
        &KEYS[self as usize]
    }

    /// The key of that name (upper case), if it is one.
    pub fn from_name(name: &str) -> Option<K> {
        KEYS.iter()
            .position(|k| k.name == name)
            .map(|i| ALL_KEYS[i])
    }
}
