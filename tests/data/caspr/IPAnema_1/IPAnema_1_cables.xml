<?xml version="1.0" encoding="utf-8"?>
<cables default_cable_set="original">
  <cable_set id="original">
    <cable_ideal name="cable 1" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>-2.0 1.5 2.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>-0.06 0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 2" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>2.0 1.5 2.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0.06 0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 3" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>2.0 -1.5 2.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0.06 -0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 4" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>-2.0 -1.5 2.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>-0.06 -0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 5" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>-2.0 1.5 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>-0.06 0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 6" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>2.0 1.5 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0.06 0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 7" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>2.0 -1.5 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0.06 -0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 8" attachment_reference="joint">
      <properties>
        <force_min>0.0</force_min>
        <force_max>720</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>-2.0 -1.5 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>-0.06 -0.06 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
</cables>
