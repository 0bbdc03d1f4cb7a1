//! What a thread costs to wake on this machine: `rustc -O wake_latency.rs && ./wake_latency`.
//! A yield (what an idle rayon worker does 33 times before it sleeps), a park/unpark round
//! trip between two threads (a sleeping worker woken for the next pass, and back), and a
//! spin round trip (a helper that waits spinning on an atomic, as `dem::team` does).
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

fn main() {
    let t = Instant::now();
    for _ in 0..100_000 {
        std::thread::yield_now();
    }
    println!("yield {:?} per call", t.elapsed() / 100_000);

    let flag = Arc::new(AtomicU64::new(0));
    let f2 = Arc::clone(&flag);
    let main = std::thread::current();
    let h = std::thread::spawn(move || {
        for k in 1..=2000u64 {
            while f2.load(Ordering::Acquire) != 2 * k - 1 {
                std::thread::park();
            }
            f2.store(2 * k, Ordering::Release);
            main.unpark();
        }
    });
    let t = Instant::now();
    for k in 1..=2000u64 {
        flag.store(2 * k - 1, Ordering::Release);
        h.thread().unpark();
        while flag.load(Ordering::Acquire) != 2 * k {
            std::thread::park();
        }
    }
    println!("park/unpark round trip {:?}", t.elapsed() / 2000);
    h.join().unwrap();

    let flag = Arc::new(AtomicU64::new(0));
    let f2 = Arc::clone(&flag);
    let h = std::thread::spawn(move || {
        for k in 1..=200_000u64 {
            while f2.load(Ordering::Acquire) != 2 * k - 1 {
                std::hint::spin_loop();
            }
            f2.store(2 * k, Ordering::Release);
        }
    });
    let t = Instant::now();
    for k in 1..=200_000u64 {
        flag.store(2 * k - 1, Ordering::Release);
        while flag.load(Ordering::Acquire) != 2 * k {
            std::hint::spin_loop();
        }
    }
    println!("spin round trip {:?}", t.elapsed() / 200_000);
    h.join().unwrap();
}
