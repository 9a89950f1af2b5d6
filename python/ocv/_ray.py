"""Passes on a Ray cluster: the Python half of ``--ray``.

``connect(address, threads)`` joins (or starts) a Ray cluster and returns ``submit``,
which the native driver calls with batches of ``(chain, job)`` pairs (a job is one
render pass, as JSON). The passes run on a pool of Ray actors, one per ``threads`` CPUs
of the cluster, each a worker process that keeps the scene it loaded and the integrator
of every chain it was given. A chain is one method's passes: pooled and adaptive
estimators carry what they learnt from one pass into the next, so a chain always goes to
the same actor, which runs its calls in the order they were sent; independent passes
(``chain`` ``None``: a reference's) are spread over the actors in turn. ``submit`` yields
the answers (bytes) in the order of the jobs, whatever order they finish in, so the
driver adds them exactly as a local run would.

Every node needs the ``ocv`` package (the same version) and the scene's files at the same
absolute path as on the driver.
"""


class _Worker:
    """One Ray actor: renders jobs with ``ocv._ocv.run_job`` in the order sent."""

    def render(self, job):
        from . import _ocv

        return _ocv.run_job(job)


def connect(address, threads):
    try:
        import ray
    except ImportError as e:
        raise RuntimeError("--ray needs Ray: pip install ray") from e
    if not ray.is_initialized():
        if address == "local":
            ray.init(include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    threads = max(1, int(threads))
    cpus = int(ray.cluster_resources().get("CPU", 1))
    if cpus < threads:
        raise RuntimeError(
            f"the Ray cluster has {cpus} CPUs, fewer than --ray-threads {threads}")
    actor = ray.remote(num_cpus=threads, max_restarts=0)(_Worker)
    workers = [actor.remote() for _ in range(cpus // threads)]
    sticky = {}
    turn = [0]

    def pick(chain):
        if chain is None:
            turn[0] += 1
            return workers[turn[0] % len(workers)]
        if chain not in sticky:
            sticky[chain] = workers[len(sticky) % len(workers)]
        return sticky[chain]

    def submit(jobs):
        refs = [pick(chain).render.remote(job) for chain, job in jobs]

        def answers():
            for i, r in enumerate(refs):
                out = ray.get(r)
                refs[i] = None  # lets Ray free the answer once added
                yield out

        return answers()

    return submit
