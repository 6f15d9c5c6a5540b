use sweep::sim::*;
fn main() {
    let film = if std::env::args().nth(1).as_deref() == Some("thin") { Film::Thin } else { Film::Thick };
    let n: u32 = std::env::args().nth(2).map(|x| x.parse().unwrap()).unwrap_or(4096);
    let every: u64 = std::env::args().nth(3).map(|x| x.parse().unwrap()).unwrap_or(1);
    let p = Params { film, n, ..Params::default() };
    let mut s = Sim::new(&p).unwrap();
    let steps: u64 = std::env::args().nth(4).map(|x| x.parse().unwrap()).unwrap_or(3_000_000);
    for e in 0..steps {
        let st = s.step();
        if e % every == 0 {
            if let Err(err) = s.validate() {
                println!("after step {e} ({st:?}) at t = {}: {err}; counts {:?}", s.now(), s.counts());
                return;
            }
        }
    }
    println!("ok t={} {:?}", s.now(), s.counts());
}
