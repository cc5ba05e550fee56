//! `faac.VirtualRobot`: the virtual UR robot (`faac_ur::rtde::server::VirtualRobot`, what
//! `faac virtual-robot` serves) on loopback, for ur_rtde tests and examples.

use std::net::{IpAddr, SocketAddr};

use faac_control::plant::PlantParams;
use faac_ur::rtde::plant::PaperPlant;
use faac_ur::rtde::server::{Listen, Model, ServerConfig, VirtualRobot as Server, HOME_POSE};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// VirtualRobot(host="127.0.0.1", port=30004, script_port=30002, dashboard_port=29999,
/// model="ur10e", surface_z=0.195, stiffness=1e4, lockstep=False)
///
/// The virtual UR robot serving RTDE, the script port and the dashboard on a loopback
/// address, with the study's motion model (the paper's inner loop against a contact plane at
/// height `surface_z`, m, of `stiffness`, N/m). It serves from construction until `close()` or
/// the end of a `with` block. Port 0 picks a free port (see `rtde_port`); ur_rtde always
/// connects to 30004, so give each robot its own loopback address (127.0.0.21, ...).
#[pyclass(module = "faac")]
pub struct VirtualRobot {
    server: Option<Server>,
}

fn addr(a: SocketAddr) -> (String, u16) {
    (a.ip().to_string(), a.port())
}

impl VirtualRobot {
    fn server(&self) -> PyResult<&Server> {
        self.server.as_ref().ok_or_else(|| PyRuntimeError::new_err("the virtual robot is closed"))
    }
}

#[pymethods]
impl VirtualRobot {
    #[new]
    #[pyo3(signature = (host = "127.0.0.1", port = 30004, script_port = 30002, dashboard_port = 29999, model = "ur10e", surface_z = 0.195, stiffness = 1e4, lockstep = false))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the keyword arguments of `faac virtual-robot`, as Python sees them"
    )]
    fn new(
        py: Python<'_>,
        host: &str,
        port: u16,
        script_port: u16,
        dashboard_port: u16,
        model: &str,
        surface_z: f64,
        stiffness: f64,
        lockstep: bool,
    ) -> PyResult<Self> {
        let ip: IpAddr = host
            .parse()
            .map_err(|_| PyValueError::new_err(format!("host {host:?}: expected an IP address")))?;
        if !ip.is_loopback() {
            return Err(PyValueError::new_err(format!(
                "host {host}: the virtual robot listens on loopback addresses only"
            )));
        }
        let model = Model::from_name(model).ok_or_else(|| {
            PyValueError::new_err(format!("model {model:?}: expected one of {}", Model::names()))
        })?;
        if !(surface_z.is_finite() && surface_z.abs() <= 2.0) {
            return Err(PyValueError::new_err("surface_z: expected a height in [-2, 2] m"));
        }
        if !(0.0..=1e8).contains(&stiffness) {
            return Err(PyValueError::new_err("stiffness: expected a number in [0, 1e8] N/m"));
        }
        let mut config = ServerConfig::new(model);
        config.lockstep = lockstep;
        config.plant = Box::new(PaperPlant::new(
            HOME_POSE,
            1.0 / model.rate(),
            PlantParams::paper(),
            surface_z,
            stiffness,
        ));
        let listen = Listen {
            rtde: SocketAddr::new(ip, port),
            script: SocketAddr::new(ip, script_port),
            dashboard: SocketAddr::new(ip, dashboard_port),
        };
        let server = py
            .allow_threads(|| Server::start(config, listen))
            .map_err(|e| PyOSError::new_err(e.to_string()))?;
        Ok(VirtualRobot { server: Some(server) })
    }

    /// The RTDE address (host, port).
    #[getter]
    fn rtde_addr(&self) -> PyResult<(String, u16)> {
        Ok(addr(self.server()?.rtde_addr))
    }

    /// The script port's address (host, port).
    #[getter]
    fn script_addr(&self) -> PyResult<(String, u16)> {
        Ok(addr(self.server()?.script_addr))
    }

    /// The dashboard's address (host, port).
    #[getter]
    fn dashboard_addr(&self) -> PyResult<(String, u16)> {
        Ok(addr(self.server()?.dashboard_addr))
    }

    /// The plant's TCP pose (x, y, z, rx, ry, rz), base frame, m and rad.
    #[getter]
    fn pose(&self) -> PyResult<[f64; 6]> {
        Ok(self.server()?.pose())
    }

    /// The robot controller's time (s).
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.server()?.time())
    }

    /// Stops serving and closes every connection (again: nothing).
    fn close(&mut self, py: Python<'_>) {
        if let Some(mut s) = self.server.take() {
            py.allow_threads(move || s.shutdown());
        }
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, py: Python<'_>, _args: &Bound<'_, pyo3::types::PyTuple>) -> bool {
        self.close(py);
        false
    }
}
