//! ParaView snapshots: one LZ4-compressed VTU file per snapshot (in a distributed run one
//! per rank and a `.pvtu`) and a `.pvd` collection.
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
use vtkio::IOBuffer;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, ElementType, UnstructuredGridPiece,
    Version, VertexNumbers, Vtk,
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
    write_piece(path, &title(sim), particle_piece(sim, true))
}

/// A distributed run's snapshot `stem` in `dir` (every rank calls it): each rank's own
/// fluid particles in `stem/rank_<r>.vtu` (rank 0's with the boundary and body particles),
/// and from rank 0 `stem.pvtu`, which ParaView opens as one data set of all the pieces.
/// Returns the `.pvtu`'s file name.
pub fn write_rank_piece<S: SimSpace>(
    sim: &Simulation<S>,
    dir: &Path,
    stem: &str,
) -> Result<String> {
    let (rank, ranks) = sim.rank();
    let piece_name = |r: usize| format!("{stem}/rank_{r:04}.vtu");
    std::fs::create_dir_all(dir.join(stem))
        .with_context(|| format!("creating {}", dir.join(stem).display()))?;
    let piece = particle_piece(sim, rank == 0);
    let pvtu = (rank == 0).then(|| pvtu_text(&piece, (0..ranks).map(piece_name)));
    write_piece(&dir.join(piece_name(rank)), &title(sim), piece)?;
    let name = format!("{stem}.pvtu");
    if let Some(text) = pvtu {
        super::write_atomic(&dir.join(&name), text.as_bytes())?;
    }
    Ok(name)
}

fn title<S: SimSpace>(sim: &Simulation<S>) -> String {
    format!("rheosph {} t={}", sim.case.name, sim.t)
}

/// The `.pvtu` of pieces laid out as `like` (its point data's names, types and
/// components), in the files `sources`.
fn pvtu_text(like: &UnstructuredGridPiece, sources: impl Iterator<Item = String>) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData>\n",
    );
    for a in &like.data.point {
        if let Attribute::DataArray(d) = a {
            let components = match d.elem {
                ElementType::Vectors => 3,
                ElementType::Scalars { num_comp, .. } => num_comp,
                _ => 1,
            };
            s.push_str(&format!(
                "      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{components}\"/>\n",
                type_name(&d.data),
                d.name
            ));
        }
    }
    s.push_str("    </PPointData>\n    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n    </PPoints>\n");
    for src in sources {
        s.push_str(&format!("    <Piece Source=\"{src}\"/>\n"));
    }
    s.push_str("  </PUnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The VTK type name of a buffer's elements.
fn type_name(b: &IOBuffer) -> &'static str {
    match b {
        IOBuffer::Bit(_) => "Bit",
        IOBuffer::U8(_) => "UInt8",
        IOBuffer::I8(_) => "Int8",
        IOBuffer::U16(_) => "UInt16",
        IOBuffer::I16(_) => "Int16",
        IOBuffer::U32(_) => "UInt32",
        IOBuffer::I32(_) => "Int32",
        IOBuffer::U64(_) => "UInt64",
        IOBuffer::I64(_) => "Int64",
        IOBuffer::F32(_) => "Float32",
        IOBuffer::F64(_) => "Float64",
    }
}

/// This process's fluid particles as a VTU piece, with `extras` the boundary and body
/// wall particles too.
fn particle_piece<S: SimSpace>(sim: &Simulation<S>, extras: bool) -> UnstructuredGridPiece {
    let f = &sim.fluid;
    let wall = sim.repulsive.as_ref().filter(|_| extras);
    let nb = wall.map_or(0, |w| w.pos.len());
    let body = sim.body.as_ref().filter(|_| extras);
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
    vertices(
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
