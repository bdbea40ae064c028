"""PMM campaigns: reading (CSV folder or HDF5; time series and/or a static captive table), validation,
plausibility checks, derived accelerations, prime system."""
from shipid.data.campaign import Campaign, Particulars, STATIC_TEST_TYPES, TEST_TYPES
from shipid.data.read import read_campaign
from shipid.data.static import static_table
from shipid.data.write import write_campaign_csv, write_campaign_hdf5, write_static_csv

__all__ = ["Campaign", "Particulars", "TEST_TYPES", "STATIC_TEST_TYPES", "read_campaign", "static_table",
           "write_campaign_csv", "write_campaign_hdf5", "write_static_csv"]
