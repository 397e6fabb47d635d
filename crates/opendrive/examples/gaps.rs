fn main() {
    let path = std::env::args().nth(1).unwrap();
    let net = tractrix_opendrive::parse_file(&path).unwrap();
    let mut v = Vec::new();
    for road in &net.roads {
        for (i, pair) in road.geometries.windows(2).enumerate() {
            let (g, n) = (&pair[0], &pair[1]);
            let e = g.end();
            let d = (e.x - n.x).hypot(e.y - n.y);
            let dh = (e.hdg - n.hdg).sin().abs();
            v.push((d, dh, road.id.clone(), i, g.kind.tag(), g.length, g.s + g.length - n.s));
        }
    }
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    for x in v.iter().take(8) { println!("{x:?}"); }
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    for x in v.iter().take(5) { println!("{x:?}"); }
}
