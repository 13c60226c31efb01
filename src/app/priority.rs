//! Background threads yield the CPU to the window: the simulation and sweep threads run at a
//! lower scheduling priority, so on a busy machine (two cores, a software rasteriser) the frame
//! is drawn first and the background work takes what is left instead of an equal share.

/// Nice value of background threads (0 = normal, 19 = lowest): a CFS weight ~10× below the
/// UI's, so a contended core goes to the frame ~90 % of the time.
pub const BACKGROUND_NICE: i32 = 10;

/// Lowers the calling thread's priority to [`BACKGROUND_NICE`]. Best effort: where the platform
/// has no per-thread priority (or refuses), the thread simply keeps its priority.
pub fn lower_current_thread() {
    #[cfg(target_os = "linux")]
    {
        // On Linux PRIO_PROCESS with who = 0 applies to the calling thread only.
        // SAFETY: a plain system call with no pointers; failure is reported by its return value.
        let _ = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, BACKGROUND_NICE) };
    }
}
