//! Hostile input to the library, one test per class of issue 24 that the library owns: a CSV header with a coordinate out of place, a malformed `--prim`, joints of huge per-knot parameters, normals under singular and tiny transforms.

use matspline::formats::knot_file::{Format, parse};

/// Class 19: `x,y,w,tension` skips `z`; coordinates are positional (a line of three numbers is
/// `x,y,z`), so the header is refused for what it is, not as a name given twice.
#[test]
fn a_csv_width_without_z_is_out_of_place_not_named_twice() {
    let e = parse("x,y,w,tension\n0,0,1,0\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("column 3: `w` is out of place") && e.contains("`x,y,z,w`"),
        "{e}"
    );
    assert!(!e.contains("twice"), "{e}");
    let e = parse("x,y,tension,z\n0,0,0,1\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(e.contains("column 4: `z` is out of place"), "{e}");
    // A coordinate the header has, named again, is named twice.
    let e = parse("x,y,z,tension,z\n0,0,0,0,0\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(e.contains("column 5: `z` is named twice"), "{e}");
    // The documented form reads.
    let c = parse("x,y,z,w,tension\n0,0,0,2,0.5\n", Format::Csv).unwrap();
    assert_eq!(c[0].knots[0].w, 2.0);
    assert_eq!(
        c[0].params.as_ref().unwrap()[0],
        vec![("tension".to_string(), 0.5)]
    );
}
