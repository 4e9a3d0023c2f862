//! `heft serve`: the designer in the browser.

use clap::Args;
use heft::serve::{ServeOptions, Server, DEFAULT_ADDR};
use std::net::SocketAddr;
use std::path::PathBuf;

/// Arguments of `heft serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Address to listen on (another than 127.0.0.1 exposes the designer to the network).
    #[arg(long, default_value = DEFAULT_ADDR)]
    pub addr: String,
    /// Folder of perception model JSON files the page may choose by name.
    #[arg(long, value_name = "DIR")]
    pub models: Option<PathBuf>,
    /// Largest upload (request body), MB.
    #[arg(long, default_value_t = 64)]
    pub max_upload_mb: u64,
    /// Open the page in the system's browser.
    #[arg(long)]
    pub open: bool,
    /// A host name the page may be reached by besides IP addresses and localhost (e.g. a LAN name or a proxy's); repeatable.
    #[arg(long, value_name = "NAME")]
    pub allow_host: Vec<String>,
    /// A study folder (`heft study new`) to run: the headset page at /study, the experimenter's console at /study/console.
    #[arg(long, value_name = "DIR")]
    pub study: Option<PathBuf>,
    /// Serve HTTPS with the server's own certificate (made once and kept; its SHA-256 fingerprint is printed): a headset's browser grants WebXR over the network only to HTTPS.
    #[arg(long)]
    pub tls: bool,
    /// Folder of the HTTPS certificate (default: $XDG_CONFIG_HOME/heft/tls or ~/.config/heft/tls).
    #[arg(long, value_name = "DIR", requires = "tls")]
    pub tls_dir: Option<PathBuf>,
}

/// Runs `heft serve` until the process is stopped.
pub fn run(args: &ServeArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let addr: SocketAddr = args.addr.parse().map_err(|_| {
        heft::Error::invalid(
            "--addr",
            format!("'{}': expected IP:PORT, e.g. {DEFAULT_ADDR}", args.addr),
        )
    })?;
    if let Some(dir) = &args.models {
        if !dir.is_dir() {
            return Err(heft::Error::invalid(
                "--models",
                format!("{} is not a folder of model JSON files", dir.display()),
            )
            .into());
        }
    }
    if let Some(bad) = args
        .allow_host
        .iter()
        .find(|h| h.is_empty() || h.contains(|c: char| c.is_whitespace() || matches!(c, ':' | '/')))
    {
        return Err(heft::Error::invalid(
            "--allow-host",
            format!("'{bad}': expected a host name without a port, e.g. heft.lan"),
        )
        .into());
    }
    let tls_dir = match (args.tls, &args.tls_dir) {
        (false, _) => None,
        (true, Some(d)) => Some(d.clone()),
        (true, None) => Some(heft::serve::tls::default_dir().ok_or_else(|| {
            heft::Error::invalid(
                "--tls-dir",
                "no HOME or XDG_CONFIG_HOME to keep the certificate in: give --tls-dir DIR",
            )
        })?),
    };
    if !(1..=4096).contains(&args.max_upload_mb) {
        return Err(heft::Error::invalid("--max-upload-mb", "expected 1 to 4096").into());
    }
    let server = Server::bind(ServeOptions {
        addr,
        models_dir: args.models.clone(),
        max_body_bytes: args.max_upload_mb << 20,
        allowed_hosts: args.allow_host.clone(),
        study_dir: args.study.clone(),
        tls_dir,
        ..ServeOptions::default()
    })?;
    let scheme = if server.is_tls() { "https" } else { "http" };
    let url = format!("{scheme}://{}", server.addr());
    if !server.addr().ip().is_loopback() {
        eprintln!(
            "warning: heft serve listens on {}: anyone who reaches this address can use the designer",
            server.addr()
        );
    }
    writeln!(out, "heft designer at {url}  (Ctrl-C to stop)")?;
    if let Some(fp) = &server.state().tls_fingerprint {
        writeln!(out, "HTTPS certificate SHA-256 {fp}")?;
    }
    if let Some(dir) = &args.study {
        writeln!(
            out,
            "study {}: headset page {url}/study, console {url}/study/console",
            dir.display()
        )?;
    }
    out.flush()?;
    if args.open {
        let opener = if cfg!(target_os = "macos") {
            "open"
        } else {
            "xdg-open"
        };
        if let Err(e) = std::process::Command::new(opener).arg(&url).spawn() {
            eprintln!("warning: could not open a browser ({opener}: {e}); open {url} yourself");
        }
    }
    server.run();
    Ok(())
}
