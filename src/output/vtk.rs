//! ParaView snapshots: one LZ4-compressed VTU file per snapshot and a `.pvd` collection.
//!
//! LZ4 (`vtkLZ4DataCompressor`, read by ParaView 5.5 and later) rather than zlib: `vtkio`
//! feeds its zlib encoder one value at a time, and `flate2` clears its 32 kB output buffer
//! on every such write, which made a snapshot cost 3.5 µs per particle; with LZ4 it is about
//! 0.7 µs, for files about a quarter larger than zlib at level 1.

use crate::rheology::{deformation, magnitude};
use crate::sim::{SimSpace, Simulation};
use crate::space::Coords;
use anyhow::{Context, Result};
use std::path::Path;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, UnstructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

/// Particle kind field in snapshots.
pub const KIND_FLUID: u8 = 0;
/// Particle kind field in snapshots: wall particle of the rigid body (pressure: the method.md §6
/// sampled wall pressure).
pub const KIND_BODY: u8 = 1;
/// Particle kind field in snapshots: repulsive boundary particle.
pub const KIND_BOUNDARY: u8 = 2;

/// A point or vector of the space `S` in ParaView's three coordinates (x, y, z): a 2D
/// `[x, z]` lies in the plane y = 0.
pub fn xyz<S: SimSpace>(v: S::Vector) -> [f64; 3] {
    if S::DIM == 3 {
        [v[0], v[1], v[2]]
    } else {
        [v[0], 0.0, v.vertical()]
    }
}

/// Writes the fluid, boundary and body wall particles to `path` (a `.vtu`).
pub fn write_vtu<S: SimSpace>(sim: &Simulation<S>, path: &Path) -> Result<()> {
    let f = &sim.fluid;
    let wall = sim.repulsive.as_ref();
    let nb = wall.map_or(0, |w| w.pos.len());
    let body = sim.body.as_ref();
    let n = f.len() + nb + body.map_or(0, |b| b.local.len());
    let mut points = Vec::with_capacity(3 * n);
    let mut vel = Vec::with_capacity(3 * n);
    let mut p = Vec::with_capacity(n);
    let mut rho = Vec::with_capacity(n);
    let mut kind = Vec::with_capacity(n);
    let mut id = Vec::with_capacity(n);
    let mut mu = Vec::with_capacity(n);
    let mut shear = Vec::with_capacity(n);
    let grad_u = sim.velocity_gradients();
    for (i, g) in grad_u.iter().enumerate() {
        mu.push(f.mu_of(i));
        shear.push(magnitude(&deformation(g)));
        points.extend(xyz::<S>(f.pos[i]));
        vel.extend(xyz::<S>(f.vel[i]));
        p.push(f.pressure(i, &sim.eos));
        rho.push(f.rho[i]);
        kind.push(KIND_FLUID);
        id.push(f.id[i]);
    }
    if let Some(w) = wall {
        for (k, x) in w.pos.iter().enumerate() {
            points.extend(xyz::<S>(*x));
            vel.extend([0.0, 0.0, 0.0]);
            p.push(0.0);
            rho.push(sim.eos.rho0);
            kind.push(KIND_BOUNDARY);
            id.push(k as u32);
            mu.push(0.0);
            shear.push(0.0);
        }
    }
    if let Some(b) = body {
        for k in 0..b.local.len() {
            points.extend(xyz::<S>(b.wall_pos(k)));
            vel.extend(xyz::<S>(b.vel));
            p.push(b.wall_p[k]);
            rho.push(sim.eos.rho0);
            kind.push(KIND_BODY);
            id.push(k as u32);
            mu.push(0.0);
            shear.push(0.0);
        }
    }
    let piece = vertices(
        points,
        vec![
            Attribute::vectors("velocity").with_data(vel),
            Attribute::scalars("pressure", 1).with_data(p),
            Attribute::scalars("density", 1).with_data(rho),
            Attribute::scalars("kind", 1).with_data(kind),
            Attribute::scalars("id", 1).with_data(id),
            Attribute::scalars("viscosity", 1).with_data(mu),
            Attribute::scalars("shear_rate", 1).with_data(shear),
        ],
    );
    write_piece(
        path,
        &format!("rheosph {} t={}", sim.case.name, sim.t),
        piece,
    )
}

/// Writes surface points (a body's wall particles) with their outward `normals` and the
/// scalar `fields` to `path` (a `.vtu`): what ParaView colours a body's surface with.
pub fn write_surface_vtu(
    path: &Path,
    title: &str,
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    fields: &[(&str, &[f64])],
) -> Result<()> {
    let mut point = vec![Attribute::vectors("normal").with_data(normals.concat())];
    for (name, v) in fields {
        point.push(Attribute::scalars(*name, 1).with_data(v.to_vec()));
    }
    write_piece(path, title, vertices(points.concat(), point))
}

/// Points (x, y, z, x, y, z, …) as vertex cells with the point data `point`.
fn vertices(points: Vec<f64>, point: Vec<Attribute>) -> UnstructuredGridPiece {
    let n = points.len() / 3;
    UnstructuredGridPiece {
        points: points.into(),
        cells: Cells {
            cell_verts: VertexNumbers::XML {
                connectivity: (0..n as u64).collect(),
                offsets: (1..=n as u64).collect(),
            },
            types: vec![CellType::Vertex; n],
        },
        data: Attributes {
            point,
            cell: vec![],
        },
    }
}

/// Writes one unstructured-grid piece as an LZ4-compressed VTU file.
fn write_piece(path: &Path, title: &str, piece: UnstructuredGridPiece) -> Result<()> {
    let vtk = Vtk {
        version: Version::new_xml(1, 0),
        byte_order: ByteOrder::LittleEndian,
        title: title.to_string(),
        file_path: None,
        data: DataSet::inline(piece),
    };
    let xml = vtk
        .try_into_xml_format(vtkio::xml::Compressor::LZ4, 1)
        .context("converting the snapshot to VTU")?;
    let mut buf = Vec::new();
    xml.write(&mut buf).context("encoding the VTU snapshot")?;
    super::write_atomic(path, &buf)
}

/// Writes the `.pvd` collection listing `(time, file name)` snapshots.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in entries {
        s.push_str(&format!(
            "    <DataSet timestep=\"{t:.9e}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"
        ));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    super::write_atomic(path, s.as_bytes())
}
