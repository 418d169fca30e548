"""What a run keeps: the time series, the .viser replay, the MCAP file and its Foxglove topics."""
