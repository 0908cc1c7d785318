//! VTK XML PolyData (`.vtp`, appended raw binary, little endian, UInt64 headers) and ParaView
//! collection (`.pvd`) files, written by hand: the format is a short XML header followed by
//! length-prefixed binary arrays.

use screwdem::DVec3;

/// Data of one point array.
pub enum PointArray<'a> {
    Scalars(&'a [f64]),
    Vectors(&'a [DVec3]),
    Integers(&'a [i64]),
}

/// A named point array.
pub struct Field<'a> {
    pub name: &'a str,
    pub data: PointArray<'a>,
}

/// Serialises points (as vertex cells, so every viewer draws them) with point fields.
pub fn polydata(points: &[DVec3], fields: &[Field]) -> Vec<u8> {
    let n = points.len();
    let mut xml = String::new();
    let mut blobs: Vec<Vec<u8>> = Vec::new();
    let mut offset = 0usize;
    let mut add_blob = |bytes: Vec<u8>, blobs: &mut Vec<Vec<u8>>| -> usize {
        let at = offset;
        offset += 8 + bytes.len();
        blobs.push(bytes);
        at
    };
    let f64s = |v: &mut Vec<u8>, x: f64| v.extend_from_slice(&x.to_le_bytes());
    let mut pts = Vec::with_capacity(24 * n);
    for p in points {
        f64s(&mut pts, p.x);
        f64s(&mut pts, p.y);
        f64s(&mut pts, p.z);
    }
    xml.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n");
    xml.push_str(&format!("<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"));
    let at = add_blob(pts, &mut blobs);
    xml.push_str(&format!(
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{at}\"/></Points>\n"
    ));
    xml.push_str("<PointData>\n");
    for f in fields {
        let (ty, comps, bytes) = match &f.data {
            PointArray::Scalars(v) => ("Float64", 1, v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>()),
            PointArray::Vectors(v) => {
                ("Float64", 3, v.iter().flat_map(|p| [p.x, p.y, p.z]).flat_map(|x| x.to_le_bytes()).collect())
            }
            PointArray::Integers(v) => ("Int64", 1, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        };
        let at = add_blob(bytes, &mut blobs);
        xml.push_str(&format!("<DataArray type=\"{ty}\" Name=\"{}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{at}\"/>\n", f.name));
    }
    xml.push_str("</PointData>\n");
    let connectivity: Vec<u8> = (0..n as i64).flat_map(|k| k.to_le_bytes()).collect();
    let offsets: Vec<u8> = (1..=n as i64).flat_map(|k| k.to_le_bytes()).collect();
    let c_at = add_blob(connectivity, &mut blobs);
    let o_at = add_blob(offsets, &mut blobs);
    xml.push_str(&format!("<Verts><DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{c_at}\"/><DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{o_at}\"/></Verts>\n"));
    xml.push_str("</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_");
    let mut out = xml.into_bytes();
    for b in blobs {
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
        out.extend_from_slice(&b);
    }
    out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    out
}

/// A ParaView collection listing `(time, relative file name)` frames.
pub fn collection(frames: &[(f64, String)]) -> Vec<u8> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in frames {
        s.push_str(&format!("<DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s.into_bytes()
}

/// Serialises triangles (each its own three points) as polygons with an integer cell field
/// `wall`.
pub fn mesh_polydata(triangles: &[[DVec3; 3]], wall: &[i64]) -> Vec<u8> {
    let n_cells = triangles.len();
    let n_points = 3 * n_cells;
    let mut blobs: Vec<Vec<u8>> = Vec::new();
    let mut offset = 0usize;
    let mut add = |bytes: Vec<u8>, blobs: &mut Vec<Vec<u8>>| {
        let at = offset;
        offset += 8 + bytes.len();
        blobs.push(bytes);
        at
    };
    let points: Vec<u8> =
        triangles.iter().flatten().flat_map(|p| [p.x, p.y, p.z]).flat_map(|x| x.to_le_bytes()).collect();
    let p_at = add(points, &mut blobs);
    let w_at = add(wall.iter().flat_map(|x| x.to_le_bytes()).collect(), &mut blobs);
    let c_at = add((0..n_points as i64).flat_map(|k| k.to_le_bytes()).collect(), &mut blobs);
    let o_at = add((1..=n_cells as i64).flat_map(|k| (3 * k).to_le_bytes()).collect(), &mut blobs);
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
    );
    xml.push_str(&format!("<Piece NumberOfPoints=\"{n_points}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{n_cells}\">\n"));
    xml.push_str(&format!("<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{p_at}\"/></Points>\n"));
    xml.push_str(&format!("<CellData Scalars=\"wall\"><DataArray type=\"Int64\" Name=\"wall\" format=\"appended\" offset=\"{w_at}\"/></CellData>\n"));
    xml.push_str(&format!("<Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{c_at}\"/><DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{o_at}\"/></Polys>\n"));
    xml.push_str("</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_");
    let mut out = xml.into_bytes();
    for b in blobs {
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
        out.extend_from_slice(&b);
    }
    out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    out
}
