//! The materials the strength check knows (docs/loads.md): plate materials by name with
//! their density, Young's modulus, tensile and bearing strength, and pin materials with
//! their shear strength, each with its data source.
//!
//! Entry points: [`PLATE_MATERIALS`], [`PIN_MATERIALS`], [`Props`].

/// A plate material's properties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateMaterial {
    /// Its name, as the sheets print it.
    pub name: &'static str,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Young's modulus (in the plate's plane; for buckling, in bending), Pa.
    pub modulus_pa: f64,
    /// Tensile strength used for net section and bending (yield where the material
    /// yields, else ultimate), Pa.
    pub strength_pa: f64,
    /// Bearing strength at a pin hole, Pa.
    pub bearing_pa: f64,
}

/// The plate materials `[fabrication] material` names.
pub const PLATE_MATERIALS: &[PlateMaterial] = &[
    // Cast acrylic, Evonik PLEXIGLAS GS technical data: 1.19 g/cm³, modulus of elasticity
    // 3300 MPa (ISO 527-2), tensile strength 80 MPa (ISO 527-2); bearing taken as the
    // compressive strength, about 110 MPa (ISO 604), derated to the tensile 80 MPa.
    PlateMaterial {
        name: "PMMA",
        density_kg_m3: 1190.0,
        modulus_pa: 3.3e9,
        strength_pa: 80e6,
        bearing_pa: 80e6,
    },
    // Woven 0/90 carbon-fibre/epoxy laminate plate (T300 3K twill prepreg, about 55 %
    // fibre volume, as sold for frames): about 1.55 g/cm³, in-plane and flexural modulus
    // 60 GPa, tensile strength 600 MPa, pin-bearing strength 400 MPa (typical data of such
    // plate; give your plate's own values with `modulus_gpa`, `strength_mpa`,
    // `bearing_mpa`).
    PlateMaterial {
        name: "carbon-fibre plate",
        density_kg_m3: 1550.0,
        modulus_pa: 60e9,
        strength_pa: 600e6,
        bearing_pa: 400e6,
    },
    // ASM Aerospace Specification Metals, aluminium 6061-T6 data sheet: 2.70 g/cm³,
    // modulus 68.9 GPa, tensile yield 276 MPa, bearing yield 386 MPa (e/D = 2).
    PlateMaterial {
        name: "aluminium 6061-T6",
        density_kg_m3: 2700.0,
        modulus_pa: 68.9e9,
        strength_pa: 276e6,
        bearing_pa: 386e6,
    },
    // Acetal homopolymer, DuPont Delrin 100 product data: 1.42 g/cm³, tensile modulus
    // 2900 MPa, yield stress 71 MPa (ISO 527); bearing taken as the yield stress.
    PlateMaterial {
        name: "POM",
        density_kg_m3: 1420.0,
        modulus_pa: 2.9e9,
        strength_pa: 71e6,
        bearing_pa: 71e6,
    },
    // Polylactide, NatureWorks Ingeo 4043D data sheet: 1.24 g/cm³, tensile modulus
    // 3.6 GPa, tensile yield 60 MPa, solid; a print is weaker across its layers and with
    // less than full infill: give its own values.
    PlateMaterial {
        name: "PLA print",
        density_kg_m3: 1240.0,
        modulus_pa: 3.6e9,
        strength_pa: 60e6,
        bearing_pa: 60e6,
    },
];

/// A pin material: its name and shear strength, Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinMaterial {
    /// Its name.
    pub name: &'static str,
    /// Shear strength, Pa.
    pub shear_pa: f64,
}

/// The pin materials `[fabrication] pin_material` names.
pub const PIN_MATERIALS: &[PinMaterial] = &[
    // Stainless steel A2-70 (ISO 3506-1: tensile strength 700 MPa), shear taken as
    // 0.6 × tensile.
    PinMaterial { name: "steel", shear_pa: 420e6 },
    // Hardened steel dowel pins (ISO 8734, 550–650 HV: tensile about 1800 MPa), shear
    // taken as 0.6 × tensile.
    PinMaterial { name: "hardened steel", shear_pa: 1080e6 },
    // ASM Aerospace Specification Metals, aluminium 6061-T6: shear strength 207 MPa.
    PinMaterial { name: "aluminium 6061-T6", shear_pa: 207e6 },
];

/// The plate's properties resolved for the check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Props {
    /// Young's modulus, Pa.
    pub modulus_pa: f64,
    /// Tensile strength, Pa.
    pub strength_pa: f64,
    /// Bearing strength, Pa.
    pub bearing_pa: f64,
}
