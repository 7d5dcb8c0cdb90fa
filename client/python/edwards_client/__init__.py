"""Python client of edwardsd (docs/python-client.md).

    from edwards_client import Client
    c = Client("127.0.0.1:50051", token=None)
    jobs = c.submit("scenes/small/negative-g.json", labels={"study": "demo"})
    for p in c.watch(jobs[0]): print(p.taps_done, p.last_phi)
    df = c.taps(jobs[0])                          # pandas DataFrame, one row per tap
    a = c.analysis(jobs, reference=jobs[0])       # the `edwards analyze --json` document
"""
import copy
import itertools
import json
import os

import grpc

from ._stubs import edwards_pb2 as pb
from ._stubs import edwards_pb2_grpc as pb_grpc
from ._stubs import health_pb2, health_pb2_grpc

__all__ = ["Client", "EdwardsError", "State", "expand_sweep", "pb"]

State = pb.Job.State  # State.Name(job.state) == "SUCCEEDED"; State.SUCCEEDED, ...
ENDED = (pb.Job.SUCCEEDED, pb.Job.FAILED, pb.Job.CANCELLED)
TAP_COLUMNS = ["tap", "phi", "phi_left", "phi_right", "kinetic_energy", "at_rest", "time",
               "steps", "relaxation_time"]
STRESS = ["sxx", "sxy", "syx", "syy"]


class EdwardsError(Exception):
    """A failed call: `code` (grpc.StatusCode), `status` ("INVALID_ARGUMENT", ...), `field`
    (the scene or request field the server names, or None) and `message`."""

    def __init__(self, code, message, field=None):
        self.code, self.message, self.field = code, message, field
        self.status = code.name if code is not None else "ERROR"
        super().__init__(f"{self.status}: {message}" +
                         (f" (field {field})" if field and field not in message else ""))

    @classmethod
    def from_rpc(cls, e):
        field = None
        for key, value in (e.trailing_metadata() or ()):
            if key == "field":
                field = value
        return cls(e.code(), e.details() or "", field)


def _name(job):
    """jobs/ID for a Job, a JobProgress, "jobs/ID" or "ID"."""
    if hasattr(job, "name") and not isinstance(job, str):
        job = job.name
    job = str(job)
    return job if job.startswith("jobs/") else "jobs/" + job


def _value_text(v):
    return v if isinstance(v, str) else json.dumps(v)


def expand_sweep(sweep):
    """The scenes of a sweep {"base": SCENE, "sweep": {"a.b": [v, ...], ...}}, as `edwards
    expand` gives them: the Cartesian product over the keys in sorted order, the last varying
    fastest; each name gets "-KEY=VALUE" per key (KEY the last segment of the dotted path)."""
    unknown = set(sweep) - {"base", "sweep"}
    if unknown:
        raise ValueError(f"{sorted(unknown)[0]}: unknown key in a sweep file")
    base, axes = sweep.get("base"), sweep.get("sweep")
    if not isinstance(base, dict):
        raise ValueError("base: must be a scene object")
    if not isinstance(axes, dict) or not axes:
        raise ValueError("sweep: must be an object of KEY: [values]")
    keys = sorted(axes)
    for k in keys:
        if not isinstance(axes[k], list) or not axes[k]:
            raise ValueError(f"sweep.{k}: must be a non-empty array of values")
    scenes = []
    for values in itertools.product(*(axes[k] for k in keys)):
        scene = copy.deepcopy(base)
        name = base.get("name") if isinstance(base.get("name"), str) else "scene"
        for key, value in zip(keys, values):
            parts = key.split(".")
            if any(not p for p in parts):
                raise ValueError(f"sweep.{key}: empty segment in the key")
            node = scene
            for p in parts[:-1]:
                if not isinstance(node.get(p), dict):
                    raise ValueError(f"sweep.{key}: base has no object '{p}' on this path")
                node = node[p]
            node[parts[-1]] = value
            name += f"-{parts[-1]}={_value_text(value)}"
        scene["name"] = name
        scenes.append(scene)
    return scenes


def _scene_text(scene):
    """A scene or sweep as a dict: from a dict, a JSON string or a path."""
    if isinstance(scene, dict):
        return scene
    if isinstance(scene, (str, os.PathLike)) and os.path.exists(scene):
        with open(scene) as f:
            text = f.read()
    elif isinstance(scene, str):
        text = scene
    else:
        raise TypeError("scene: a dict, a JSON string or a path")
    try:
        return json.loads(text)
    except ValueError as e:
        raise ValueError(f"scene: not JSON ({e})") from None


class Client:
    """edwardsd over gRPC. `token`: the bearer token of a --token-file server (default
    $EDWARDS_TOKEN), sent on submit and cancel. Every method raises EdwardsError."""

    def __init__(self, address="127.0.0.1:50051", token=None, timeout=60.0):
        self.address = address
        self.token = token if token is not None else os.environ.get("EDWARDS_TOKEN")
        self.timeout = timeout
        # All taps of a long job come in one message.
        self.channel = grpc.insecure_channel(
            address, options=[("grpc.max_receive_message_length", -1)])
        self._jobs = pb_grpc.JobsStub(self.channel)
        self._results = pb_grpc.ResultsStub(self.channel)
        self._health = health_pb2_grpc.HealthStub(self.channel) if health_pb2_grpc else None
        self._auth = [("authorization", "Bearer " + self.token)] if self.token else []

    def close(self):
        self.channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _call(self, method, request, **kw):
        try:
            return method(request, timeout=kw.pop("timeout", self.timeout), **kw)
        except grpc.RpcError as e:
            raise EdwardsError.from_rpc(e) from None

    def serving(self):
        """True when the server's health check says SERVING."""
        if self._health is None:
            raise RuntimeError("no grpc.health.v1 stubs (Debian package grpc-proto)")
        r = self._call(self._health.Check, health_pb2.HealthCheckRequest())
        return r.status == health_pb2.HealthCheckResponse.SERVING

    def submit(self, scene, labels=None, priority=0, request_id=""):
        """Queues a scene (dict, JSON text or path) and returns its Job; a sweep file gives
        one job per scene and returns the list (request_id gets "-1", "-2", ... appended, as
        `edwards submit` does)."""
        doc = _scene_text(scene)
        if isinstance(doc, dict) and "base" in doc and "sweep" in doc:
            scenes = expand_sweep(doc)
            return [self._submit(s, labels, priority,
                                 f"{request_id}-{i + 1}" if request_id else "")
                    for i, s in enumerate(scenes)]
        return self._submit(doc, labels, priority, request_id)

    def submit_sweep(self, base, sweep, labels=None, priority=0, request_id=""):
        """submit({"base": base, "sweep": sweep}): always a list of Jobs."""
        return self.submit({"base": base, "sweep": sweep}, labels, priority, request_id)

    def _submit(self, scene, labels, priority, request_id):
        request = pb.SubmitJobRequest(scene_json=json.dumps(scene), request_id=request_id,
                                      priority=priority, labels=dict(labels or {}))
        return self._call(self._jobs.SubmitJob, request, metadata=self._auth)

    def job(self, job):
        return self._call(self._jobs.GetJob, pb.GetJobRequest(name=_name(job)))

    def jobs(self, state=None, label=None, page_size=0):
        """Every job (following the pages), oldest first; state "RUNNING" or State.RUNNING,
        label "key" or "key=value"."""
        if isinstance(state, str):
            state = pb.Job.State.Value(state)
        out, token = [], ""
        while True:
            r = self._call(self._jobs.ListJobs, pb.ListJobsRequest(
                page_size=page_size, page_token=token, state=state or 0, label=label or ""))
            out.extend(r.jobs)
            token = r.next_page_token
            if not token:
                return out

    def watch(self, job, timeout=None):
        """Progress messages (JobProgress) until the job has ended: an iterator."""
        try:
            for p in self._jobs.WatchJob(pb.WatchJobRequest(name=_name(job)), timeout=timeout):
                yield p
        except grpc.RpcError as e:
            raise EdwardsError.from_rpc(e) from None

    def wait(self, job, timeout=None):
        """The job once it has ended (SUCCEEDED, FAILED or CANCELLED)."""
        for _ in self.watch(job, timeout=timeout):
            pass
        return self.job(job)

    def cancel(self, job):
        return self._call(self._jobs.CancelJob, pb.CancelJobRequest(name=_name(job)),
                          metadata=self._auth)

    def extend(self, job, taps):
        """More taps for a SUCCEEDED job: it goes on from its last tap to `taps` in all, its
        series as if it had asked for them from the start (ExtendJob). Returns the Job."""
        return self._call(self._jobs.ExtendJob, pb.ExtendJobRequest(name=_name(job), taps=taps),
                          metadata=self._auth)

    def tap_messages(self, job, page_size=0):
        out, token = [], ""
        while True:
            r = self._call(self._results.ListTaps, pb.ListTapsRequest(
                parent=_name(job), page_size=page_size, page_token=token))
            out.extend(r.taps)
            token = r.next_page_token
            if not token:
                return out

    def taps(self, job, page_size=0):
        """The job's taps: a pandas DataFrame (columns of the tap CSV, then time, steps,
        relaxation_time; sxx..syy with measure.stress; a `segregation` column of dicts with
        measure.segregation), or a dict of numpy arrays without pandas."""
        taps = self.tap_messages(job, page_size)
        columns = {c: [getattr(t, c) for t in taps] for c in TAP_COLUMNS}
        if taps and taps[0].HasField("stress"):
            for c in STRESS:
                columns[c] = [getattr(t.stress, c) for t in taps]
        if taps and taps[0].HasField("segregation"):
            columns["segregation"] = [{"heights": list(t.segregation.heights),
                                       "small_below": list(t.segregation.small_below),
                                       "large_below": list(t.segregation.large_below)}
                                      for t in taps]
        try:
            import pandas
        except ImportError:
            import numpy
            return {c: numpy.array(v, dtype=object if c == "segregation" else None)
                    for c, v in columns.items()}
        return pandas.DataFrame(columns)

    def analysis(self, jobs, reference=None, discard=0, method="kde", curves=False,
                 bootstrap=0, seed=1):
        """The `edwards analyze --json` document (a dict) of these jobs, computed by the
        server; reference defaults to the first job. discard: taps dropped from the start of
        each series, or "auto" for each series' own MSER-5 transient."""
        names = [_name(j) for j in jobs]
        if not names:
            raise ValueError("analysis: no jobs")
        auto = discard == "auto"
        if not auto and (not isinstance(discard, int) or isinstance(discard, bool)):
            raise ValueError(f"analysis: discard: {discard!r} is neither a number of taps nor 'auto'")
        request = pb.GetAnalysisRequest(jobs=names, reference=_name(reference or names[0]),
                                        discard=0 if auto else discard, discard_transient=auto,
                                        method=method, curves=curves, bootstrap=bootstrap,
                                        seed=seed)
        return json.loads(self._call(self._results.GetAnalysis, request).json)
