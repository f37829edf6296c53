def export_fmu(*a, **k): raise NotImplementedError
