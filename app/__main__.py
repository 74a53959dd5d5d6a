"""Entry point: ``python -m app [--host H] [--port P] [--viewer-port V] [--data-dir DIR]``.

Every other setting comes from the environment (``IJL_*``, see app/settings.py); ``--help``
lists them all with their variable and default."""

import argparse
import os

import uvicorn

#: Seconds a request other than an event stream (those end at once) may take to finish after
#: SIGTERM; the process exits within about this plus the pool's stop (docs/service.md).
SHUTDOWN_GRACE_S = 2


def settings_help() -> str:
    """Every setting of :class:`app.settings.Settings`: its ``IJL_`` variable, default and meaning."""
    from pydantic_core import PydanticUndefined

    from app.settings import Settings
    prefix = Settings.model_config.get("env_prefix", "")
    rows = []
    for name, f in Settings.model_fields.items():
        default = f.default_factory() if f.default is PydanticUndefined and f.default_factory else f.default
        shown = "(empty)" if default in ([], "") else str(default).lower() if isinstance(default, bool) else default
        rows.append((f"{prefix}{name}".upper(), f"default {shown}", f.description or ""))
    w0, w1 = (max(len(r[i]) for r in rows) for i in (0, 1))
    lines = [f"  {v:<{w0}}  {d:<{w1}}  {desc}".rstrip() for v, d, desc in rows]
    return ("settings (environment variables; the options above override the first four):\n"
            + "\n".join(lines))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m app", description="Serve the insect joint lab.",
                                     epilog=settings_help(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--host", default=os.environ.get("IJL_HOST", "127.0.0.1"),
                        help="interface to bind (IJL_HOST; default %(default)s: this machine only)")
    parser.add_argument("--port", type=int, default=int(os.environ.get("IJL_PORT", 8000)),
                        help="port of the dashboard and the API (IJL_PORT; default %(default)s)")
    parser.add_argument("--viewer-port", type=int, default=int(os.environ.get("IJL_VIEWER_PORT", 8080)),
                        help="port of the viser 3D viewer (IJL_VIEWER_PORT; default %(default)s)")
    parser.add_argument("--data-dir", default=os.environ.get("IJL_DATA_DIR", "data"),
                        help="where the job database and result files live (IJL_DATA_DIR; default %(default)s)")
    args = parser.parse_args(argv)
    from pydantic import ValidationError

    from app.main import create_app
    from app.settings import Settings
    try:
        settings = Settings(host=args.host, port=args.port, viewer_port=args.viewer_port, data_dir=args.data_dir)
    except ValidationError as e:  # settings are checked before anything starts
        parser.error(str(e))
    app = create_app(settings)

    class Server(uvicorn.Server):
        def handle_exit(self, sig, frame):
            # Before uvicorn waits for open connections: the event streams end at once.
            app.state.stopping.set()
            super().handle_exit(sig, frame)

    # Any other request still open after SHUTDOWN_GRACE_S is cut; then the lifespan stops the
    # viewer, the precompute and the pool (running tasks' workers are killed: their jobs stay
    # "running" in the store and are resumed at the next start).
    Server(uvicorn.Config(app, host=settings.host, port=settings.port, log_level="info",
                          timeout_graceful_shutdown=SHUTDOWN_GRACE_S)).run()


if __name__ == "__main__":
    main()
