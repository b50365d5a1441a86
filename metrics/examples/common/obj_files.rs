//! The mesh files the example drivers take: every `.obj` of a directory argument (sorted by
//! name), a file argument as it is.

pub fn obj_files(args: impl IntoIterator<Item = String>) -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for p in args {
        let p = std::path::PathBuf::from(p);
        if p.is_dir() {
            let mut v: Vec<_> = std::fs::read_dir(&p)
                .unwrap()
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "obj"))
                .collect();
            v.sort();
            files.extend(v);
        } else {
            files.push(p);
        }
    }
    files
}
