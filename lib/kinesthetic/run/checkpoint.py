"""The executed notebook written while it runs, at most once a second: papermill's engine, with
its per-cell saves rate-limited.

papermill, asked to save at each cell (``request_save_on_cell_execute``), serializes the whole
notebook at the start and the end of every cell, markdown cells included: the run command keeps a
timed-out or killed notebook's progress that way (:mod:`kinesthetic.run.execute`). This engine
saves at a cell's start or end only once :data:`EVERY_S` has passed since the last save, and always
when the notebook starts, when a cell fails and when it ends (a timeout or an interrupt ends it
too). The final file is papermill's own last write, the same with either engine.
"""

from __future__ import annotations

from papermill.engines import NBClientEngine, NotebookExecutionManager, papermill_engines

__all__ = ["ENGINE", "EVERY_S", "CheckpointEngine"]

ENGINE = "kinesthetic-checkpoint"  #: its name for ``papermill.execute_notebook(engine_name=...)``
EVERY_S = 1.0  #: the least time between two saves of a running notebook (s)


class _Manager(NotebookExecutionManager):
    """papermill's execution state, saved as the base class saves it but at most every EVERY_S."""

    _force = True  # the first save (notebook_start) is written

    def save(self, **kwargs):
        if self._force or (self.now() - self.last_save_time).total_seconds() >= EVERY_S:
            self._force = False
            super().save(**kwargs)

    def cell_exception(self, cell, cell_index=None, **kwargs):
        self._force = True  # the failed cell's state is written by the cell_complete that follows
        super().cell_exception(cell, cell_index=cell_index, **kwargs)

    def notebook_complete(self, **kwargs):
        self._force = True
        super().notebook_complete(**kwargs)


class CheckpointEngine(NBClientEngine):
    """nbclient's engine with :class:`_Manager` in place of papermill's manager."""

    @classmethod
    def execute_notebook(
        cls,
        nb,
        kernel_name,
        output_path=None,
        progress_bar=True,
        log_output=False,
        autosave_cell_every=30,
        **kwargs,
    ):
        # papermill's Engine.execute_notebook, with the manager replaced
        nb_man = _Manager(
            nb,
            output_path=output_path,
            progress_bar=progress_bar,
            log_output=log_output,
            autosave_cell_every=autosave_cell_every,
        )
        nb_man.notebook_start()
        try:
            cls.execute_managed_notebook(nb_man, kernel_name, log_output=log_output, **kwargs)
        finally:
            nb_man.cleanup_pbar()
            nb_man.notebook_complete()
        return nb_man.nb


papermill_engines.register(ENGINE, CheckpointEngine)
