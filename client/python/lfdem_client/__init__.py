"""lfdem_client: a Python client of lfdemd, the LF-DEM job service.

Standard library only; pandas, numpy, h5py and tqdm are used when installed. Paths, methods
and job states come from the contract the daemon serves (GET /v1/contract).

    from lfdem_client import Client
    c = Client("http://127.0.0.1:8080")
    job = c.submit(spec).wait()
    df = job.timeseries(["strain", "eta_r"])
"""

from .client import DEFAULT_URL, Client
from .contract import Contract
from .errors import ApiError
from .job import Job
from .sweep import Sweep

__all__ = ["ApiError", "Client", "Contract", "DEFAULT_URL", "Job", "Sweep", "__version__"]
__version__ = "0.1.0"
